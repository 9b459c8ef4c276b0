import { readFileSync } from 'node:fs';
import { parse } from 'smol-toml';
import { describe, expect, it } from 'vitest';
import { previewConfig, previewDatabaseName } from '../../../../scripts/ci/preview';
import { fromRoot } from '../../../../scripts/lib/paths';

type Db = { binding: string; database_name: string; database_id: string };
type Config = { d1_databases: Db[]; env: Record<string, { d1_databases: Db[]; r2_buckets: unknown[]; secrets: unknown }> };

describe('the preview configuration of a pull request', () => {
  const toml = readFileSync(fromRoot('wrangler.toml'), 'utf8');
  const id = '3f2a9c1e-0b4d-4e8f-9a6b-7c5d3e2f1a0b';

  it('points only env.preview’s DB at the pull request’s own database', () => {
    const before = parse(toml) as unknown as Config;
    const after = parse(previewConfig(toml, 42, id)) as unknown as Config;
    expect(after.env['preview']!.d1_databases[0]).toMatchObject({
      binding: 'DB',
      database_name: 'tessera-pr-42',
      database_id: id,
      migrations_dir: 'migrations',
    });
    expect(previewDatabaseName(42)).toBe('tessera-pr-42');
    // Everything else as it was: production, local, the preview bucket and secrets.
    expect(after.env['production']).toEqual(before.env['production']);
    expect(after.d1_databases).toEqual(before.d1_databases);
    expect(after.env['preview']!.r2_buckets).toEqual(before.env['preview']!.r2_buckets);
    expect(after.env['preview']!.secrets).toEqual(before.env['preview']!.secrets);
  });

  it('refuses a malformed pull request number or database id', () => {
    expect(() => previewConfig(toml, 0, id)).toThrow(/positive integer/);
    expect(() => previewConfig(toml, Number('x'), id)).toThrow(/positive integer/);
    expect(() => previewConfig(toml, 7, 'tessera-pr-7; rm -rf /')).toThrow(/UUID/);
    expect(() => previewConfig('[vars]\nA = "b"\n', 7, id)).toThrow(/env.preview/);
  });
});
