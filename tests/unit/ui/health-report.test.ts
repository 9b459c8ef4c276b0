import { describe, expect, it } from 'vitest';
import { describeHealth } from '../../../site/src/ui/health-report';

describe('describeHealth', () => {
  it('names each store and its latency', () => {
    expect(describeHealth({ status: 'ok', d1: { ok: true, ms: 3 }, r2: { ok: true, ms: 1 } })).toBe('D1 ok (3 ms) · R2 ok (1 ms)');
  });

  it('says which store is failing', () => {
    expect(describeHealth({ status: 'degraded', d1: { ok: true, ms: 3 }, r2: { ok: false, ms: 9 } })).toBe(
      'D1 ok (3 ms) · R2 failing (9 ms)',
    );
  });
});
