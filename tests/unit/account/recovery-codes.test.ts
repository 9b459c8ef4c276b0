import { describe, expect, it } from 'vitest';
import { recoveryCodesText } from '../../../site/src/account/recovery-codes';

describe('the recovery codes file', () => {
  it('names the account and the time, then holds each code on its own line', () => {
    const codes = ['aaaa-bbbb', 'cccc-dddd'];
    const lines = recoveryCodesText('dr.ada', codes, new Date(Date.UTC(2026, 11, 17, 9, 5))).split('\n');
    expect(lines[0]).toBe('Tessera recovery codes for dr.ada');
    expect(lines[1]).toContain('2026-12-17 09:05 UTC');
    expect(lines.filter((l) => /^[a-d]{4}-[a-d]{4}$/.test(l))).toEqual(codes);
  });
});
