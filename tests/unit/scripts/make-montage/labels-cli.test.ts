import { spawnSync } from 'node:child_process';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseCli } from '../../../../scripts/make-montage/cli-args';
import { niftiBytes } from '../../converter/fixtures';
import { scratch } from '../../converter/helpers';

const file = scratch();
const ROOT = join(import.meta.dirname, '../../../..');
// Each call starts tsx (a second or more on a busy 2-core machine), hence the tests' own timeouts.
const cli = (...args: string[]) =>
  spawnSync(join(ROOT, 'node_modules/.bin/tsx'), [join(ROOT, 'scripts/make-montage/cli.ts'), ...args], { encoding: 'utf8' });

const dims = [6, 4, 3];
const labels = () =>
  file('labels.nii', niftiBytes({ dims, datatype: 2, data: Uint8Array.from({ length: 72 }, (_, n) => (n % 6 < 2 ? 5 : 0)) }));
const study = () => file('study.nii', niftiBytes({ dims, datatype: 4, data: Int16Array.from({ length: 72 }, (_, n) => n) }));

describe('the converter command line with label maps', () => {
  it("--list-segments prints one JSON object of segments, on a study's grid with --grid", { timeout: 60_000 }, () => {
    const names = file('names.json', new TextEncoder().encode('{"5": {"name": "Lesion", "colour": "#ff8000"}}'));
    const result = cli('--list-segments', labels(), '--label-names', names, '--grid', study());
    expect(result.status, result.stderr).toBe(0);
    const lines = result.stdout.trim().split('\n');
    expect(lines).toHaveLength(1);
    const { segments } = JSON.parse(lines[0]!);
    expect(segments).toEqual([
      { value: 5, name: 'Lesion', colour: [255, 128, 0], voxels: 24, volumeMl: 0.024, centroidRas: [0.5, 1.5, 1] },
    ]);
  });

  it('--labels writes the segmentation beside the montage', { timeout: 60_000 }, () => {
    const out = file('out');
    const result = cli(study(), '--labels', labels(), '--out', out, '--json');
    expect(result.status, result.stderr).toBe(0);
    expect(JSON.parse(result.stdout)).toMatchObject({ dims, segments: [1] });
    expect(readdirSync(join(out, 'labels/1')).sort()).toEqual(['manifest.json', 'page-000.png']);
  });

  it('checks how label options go together', () => {
    expect(() => parseCli(['s.nii', '--out', 'o', '--label-names', 'n.txt'])).toThrow(/--label-names goes with --labels/);
    expect(() => parseCli(['s.nii', '--out', 'o', '--grid', 's.nii'])).toThrow(/--grid goes with --list-segments/);
    expect(() => parseCli(['s.nii', '--list-segments', 'l.nii'])).toThrow(/--list-segments takes its label map/);
    expect(parseCli(['s.nii', '--out', 'o', '--labels', 'l.nii', '--label-names', 'n.txt']).labels).toEqual([
      { labels: 'l.nii', names: 'n.txt' },
    ]);
    expect(parseCli(['--list-segments', 'l.nii', '--grid', 's.nii']).listSegments).toEqual({ labels: { labels: 'l.nii' }, grid: 's.nii' });
  });
});
