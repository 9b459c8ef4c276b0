import { describe, expect, it } from 'vitest';
import { generatePassword, hashPassword, needsRehash, passwordProblem, verifyPassword } from '../../../../worker/src/auth/password';

describe('password policy', () => {
  it('asks for 12 to 128 characters and nothing else', () => {
    expect(passwordProblem('abcdefghijk')).toMatch(/at least 12/);
    expect(passwordProblem('correct horse battery')).toBeNull();
    expect(passwordProblem('ÅÅÅÅÅÅÅÅÅÅÅb')).toBeNull();
    expect(passwordProblem('x'.repeat(129))).toMatch(/at most 128/);
  });

  it('refuses common passwords and repeated characters whatever their case', () => {
    for (const common of ['1qaz2wsx3edc', 'Password1234!', '2026sunshine!!', 'aaaaaaaaaaaaaa'])
      expect(passwordProblem(common)).toMatch(/too common/);
    expect(passwordProblem('tessellated-rainfall')).toBeNull();
  });

  it('refuses passwords built on the username', () => {
    expect(passwordProblem('house-md-forever', ['house'])).toMatch(/username/);
  });
});

describe('password hashes', () => {
  it('name their algorithm and parameters and verify only the right password and pepper', async () => {
    const hash = await hashPassword('a long enough secret', 'pepper');
    expect(hash).toMatch(/^pbkdf2-sha256\$100000\$[A-Za-z0-9_-]{22}\$[A-Za-z0-9_-]{43}$/);
    expect(await verifyPassword('a long enough secret', hash, 'pepper')).toBe(true);
    expect(await verifyPassword('a long enough secreT', hash, 'pepper')).toBe(false);
    expect(await verifyPassword('a long enough secret', hash, 'pepper2')).toBe(false);
    expect(await verifyPassword('a long enough secret', 'garbage', 'pepper')).toBe(false);
    expect(needsRehash(hash)).toBe(false);
    expect(needsRehash(hash.replace('$100000$', '$50000$'))).toBe(true);
  });

  it('salts every hash', async () => {
    expect(await hashPassword('same password here', 'p')).not.toBe(await hashPassword('same password here', 'p'));
  });

  it('makes one-time passwords that pass the policy', () => {
    const made = new Set(Array.from({ length: 50 }, generatePassword));
    expect(made.size).toBe(50);
    for (const p of made) expect(passwordProblem(p)).toBeNull();
  });
});
