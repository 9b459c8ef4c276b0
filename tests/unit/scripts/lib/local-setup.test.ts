import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterEach, describe, expect, it } from 'vitest';
import { ensureDevVars, readDevVars, SECRET_NAMES } from '../../../../scripts/lib/local-setup';

describe('ensureDevVars', () => {
  const dirs: string[] = [];
  const file = () => {
    const dir = mkdtempSync(join(tmpdir(), 'tessera-devvars-'));
    dirs.push(dir);
    return join(dir, '.dev.vars');
  };
  afterEach(() => {
    for (const dir of dirs.splice(0)) rmSync(dir, { recursive: true, force: true });
  });

  it('makes every secret wrangler.toml requires, each a fresh 256-bit value', () => {
    const path = file();
    expect(ensureDevVars(path)).toEqual([...SECRET_NAMES]);
    const values = readDevVars(path);
    expect(Object.keys(values).sort()).toEqual([...SECRET_NAMES].sort());
    for (const value of Object.values(values)) expect(value).toMatch(/^[A-Za-z0-9_-]{43}$/);
    expect(new Set(Object.values(values)).size).toBe(SECRET_NAMES.length);
    expect(wranglerRequired()).toEqual([...SECRET_NAMES].sort());
  });

  it('adds to an older checkout’s .dev.vars the secrets it lacks and keeps the values it has', () => {
    const path = file();
    writeFileSync(path, '# old\nPASSWORD_PEPPER=keep-this-pepper\nMONTAGE_URL_KEY=keep-this-key\nTOTP_KEY=keep-totp');
    expect(ensureDevVars(path)).toEqual(['DEVICE_KEY']);
    const values = readDevVars(path);
    expect(values).toMatchObject({ PASSWORD_PEPPER: 'keep-this-pepper', MONTAGE_URL_KEY: 'keep-this-key', TOTP_KEY: 'keep-totp' });
    expect(values['DEVICE_KEY']).toMatch(/^[A-Za-z0-9_-]{43}$/);
    expect(readFileSync(path, 'utf8')).toMatch(/^# old\n/);
    expect(ensureDevVars(path)).toEqual([]);
    expect(readDevVars(path)).toEqual(values);
  });
});

/** The secrets wrangler.toml requires, in every environment (they must all be the same set). */
function wranglerRequired(): string[] {
  const toml = readFileSync(new URL('../../../../wrangler.toml', import.meta.url), 'utf8');
  const lists = [...toml.matchAll(/required\s*=\s*\[([^\]]*)\]/g)].map((m) =>
    [...m[1]!.matchAll(/"([A-Z0-9_]+)"/g)].map((x) => x[1]!).sort(),
  );
  expect(lists).toHaveLength(3);
  for (const list of lists) expect(list).toEqual(lists[0]);
  return lists[0]!;
}
