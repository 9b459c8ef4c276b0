import { describe, expect, it } from 'vitest';
import { parseSince } from '../../../../scripts/admin/cli-args';

describe('admin CLI --since', () => {
  it('takes hours, days and dates', () => {
    const now = Date.UTC(2026, 0, 10);
    expect(parseSince('24h', now)).toBe(now - 86_400_000);
    expect(parseSince('7d', now)).toBe(now - 7 * 86_400_000);
    expect(parseSince('2026-01-01', now)).toBe(Date.UTC(2026, 0, 1));
    expect(() => parseSince('yesterday', now)).toThrow(/--since/);
  });
});
