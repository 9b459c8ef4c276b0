import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { describeFailure, integerOption, parseCommandLine, UsageError } from '../../../../scripts/lib/cli';
import { InputError } from '../../../../converter/errors';

const ROOT = join(import.meta.dirname, '../../../..');
const spec = { name: 'tool', usage: 'usage: tool <x> [--n N]', options: { n: { type: 'string' }, flag: { type: 'boolean' } } } as const;

describe('the shared command line', () => {
  it('parses options and positionals, and calls an unknown option or a missing value a usage error', () => {
    expect(parseCommandLine(spec, ['a', '--n', '3', '--flag'])).toMatchObject({ values: { n: '3', flag: true }, positionals: ['a'] });
    expect(() => parseCommandLine(spec, ['--nope'])).toThrow(UsageError);
    expect(() => parseCommandLine(spec, ['--n'])).toThrow(UsageError);
  });

  it('reads integer options with a floor', () => {
    expect(integerOption('n', undefined, 1)).toBeUndefined();
    expect(integerOption('n', '12', 1)).toBe(12);
    expect(() => integerOption('n', '0', 1)).toThrow(/--n must be an integer of at least 1/);
    expect(() => integerOption('n', '2.5', 1)).toThrow(UsageError);
  });

  it('reports a usage error with the usage, an input error alone, and anything else without internals', () => {
    expect(describeFailure(new UsageError('name one input'), spec)).toBe('name one input\nusage: tool <x> [--n N]');
    expect(describeFailure(new InputError('not a NIfTI file'), spec)).toBe('not a NIfTI file');
    const internal = describeFailure(new Error('SQLITE_CONSTRAINT at /work/secret/path.ts:12'), spec);
    expect(internal).not.toMatch(/SQLITE|secret/);
    expect(describeFailure(new Error('x'), { ...spec, internalError: 'nothing was written' })).toBe('nothing was written');
  });

  it('gives --help on each tool and benchmark, exit 0, with its usage (a benchmark starts nothing)', { timeout: 180_000 }, () => {
    for (const [script, usage] of [
      ['scripts/make-montage/cli.ts', /^usage: make-montage <input> --out <dir>/],
      ['scripts/datasets/cli.ts', /^usage: dataset:add -- <input> --title T/],
      ['scripts/admin/cli.ts', /^usage: admin -- <command>/],
      ['scripts/bench/render.ts', /^usage: npm run bench:render -- \[--volume/],
      ['scripts/bench/montage.ts', /^usage: npm run bench:montage/],
      ['scripts/bench/api.ts', /^usage: npm run bench:api -- \[--clients N\]/],
      ['scripts/bench/live.ts', /^usage: npm run bench:live -- \[--clients 50\]/],
      ['scripts/bench/sheet.ts', /^usage: npm run bench:sheet -- \[--entries 10000\]/],
      ['scripts/house-lengths.ts', /^usage: npm run house:lengths/],
    ] as const) {
      const result = spawnSync(join(ROOT, 'node_modules/.bin/tsx'), [join(ROOT, script), '--help'], { encoding: 'utf8', cwd: ROOT });
      expect(result.status, script).toBe(0);
      expect(result.stdout, script).toMatch(usage);
    }
  });

  it('refuses a benchmark’s wrong argument in the one shape, with its usage and no stack trace', { timeout: 60_000 }, () => {
    const result = spawnSync(join(ROOT, 'node_modules/.bin/tsx'), [join(ROOT, 'scripts/bench/render.ts'), '--size', 'wide'], {
      encoding: 'utf8',
      cwd: ROOT,
    });
    expect(result.status).toBe(1);
    expect(result.stderr).toMatch(/^bench:render: --size must be WIDTHxHEIGHT\nusage: npm run bench:render/);
    expect(result.stderr).not.toMatch(/\bat \S+\.ts:\d+/);
  });
});
