import { describe, expect, it } from 'vitest';
import { passwordStrength } from '../../../site/src/account/password-strength';

describe('the password strength meter', () => {
  it('rises with length and variety, and says how many characters are missing', () => {
    expect(passwordStrength('').score).toBe(0);
    expect(passwordStrength('short1!')).toEqual({ score: 1, hint: '5 more characters needed.' });
    expect(passwordStrength('abcdefghijkl').score).toBe(1);
    expect(passwordStrength('correct horse').score).toBe(2);
    expect(passwordStrength('Correct horse 7 battery').score).toBe(4);
    expect(passwordStrength('Correct horse 7 ba').score).toBe(3);
  });

  it('marks repeated characters down', () => {
    const repeated = passwordStrength('aaaaaaaaaaaaaaaaaaaaaa');
    expect(repeated.score).toBeLessThanOrEqual(2);
    expect(repeated.hint).toMatch(/repeated/);
  });
});
