import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { convert, listSegments } from '../../../../scripts/make-montage/convert';
import { decodeLabels } from '../../../../scripts/lib/montage-codes';
import { mhaBytes, niftiBytes } from '../fixtures';
import { scratch } from '../helpers';

const file = scratch();
const dims: [number, number, number] = [6, 5, 4];
const count = dims[0] * dims[1] * dims[2];
const sform = [
  [1, 0, 0, 0],
  [0, 1, 0, 0],
  [0, 0, 1, 0],
];
const mask = (inside: (n: number) => boolean) =>
  gzipSync(niftiBytes({ dims, datatype: 2, data: Uint8Array.from({ length: count }, (_, n) => (inside(n) ? 1 : 0)), qform: null, sform }));

/** A folder of masks as TotalSegmentator writes them: a binary NIfTI a structure, gzipped, named by it. */
function maskFolder(masks: Record<string, Uint8Array>): string {
  const dir = file('segmentations');
  mkdirSync(dir);
  for (const [name, bytes] of Object.entries(masks)) writeFileSync(join(dir, name), bytes);
  return dir;
}

describe('a folder of masks, one file a segment (TotalSegmentator)', () => {
  it('merges them into one segmentation on the study, each named by its file, empty ones and overlaps noted', async () => {
    const x = (n: number) => n % 6;
    const labels = maskFolder({
      'spleen.nii.gz': mask((n) => x(n) < 2),
      'liver.nii.gz': mask((n) => x(n) >= 4),
      // Overlaps the liver at x = 4: the kidney (earlier by path) keeps those voxels.
      'kidney_left.nii.gz': mask((n) => x(n) === 4 && n < 60),
      'aorta.nii.gz': mask(() => false),
    });
    const study = file(
      'study.nii',
      niftiBytes({ dims, datatype: 4, data: Int16Array.from({ length: count }, (_, n) => n), qform: null, sform }),
    );
    const out = file('out');
    const { segmentations } = await convert(study, out, {}, [{ labels }]);
    const { manifest, codes } = decodeLabels(join(out, 'labels/1'));
    // By path: aorta 1 (empty), kidney_left 2, liver 3, spleen 4.
    expect(manifest.segments.map((s) => [s.value, s.name, s.voxels])).toEqual([
      [2, 'kidney_left', 10],
      [3, 'liver', 2 * 5 * 4 - 10],
      [4, 'spleen', 2 * 5 * 4],
    ]);
    for (let n = 0; n < count; n++) {
      const expected = x(n) < 2 ? 4 : x(n) === 4 && n < 60 ? 2 : x(n) >= 4 ? 3 : 0;
      expect(codes[n] === 0 ? 0 : manifest.segments[codes[n]! - 1]!.value, `voxel ${n}`).toBe(expected);
    }
    expect(segmentations[0]!.notes).toEqual(
      expect.arrayContaining(['4 mask(s), a segment each, named by their files', '1 mask(s) are empty (aorta)']),
    );
  });

  it('reads a folder holding one volume file as that label map, and refuses a label map among masks', async () => {
    const multi = gzipSync(
      niftiBytes({ dims, datatype: 2, data: Uint8Array.from({ length: count }, (_, n) => [0, 3, 7][n % 3]!), qform: null, sform }),
    );
    const { segments } = await listSegments({ labels: maskFolder({ 'labels.nii.gz': multi }) });
    expect(segments.map((s) => [s.value, s.voxels])).toEqual([
      [3, 40],
      [7, 40],
    ]);
    await expect(listSegments({ labels: maskFolder({ 'a.nii.gz': mask(() => true), 'labels.nii.gz': multi }) })).rejects.toThrow(
      /mask labels\.nii\.gz holds several label values \(3, 7\): give a label map on its own, not among masks/,
    );
  });

  it('refuses masks on different grids, naming both', async () => {
    const other = gzipSync(niftiBytes({ dims: [6, 5, 3], datatype: 2, data: new Uint8Array(90), qform: null, sform }));
    const labels = maskFolder({ 'a.nii.gz': mask(() => true), 'b.nii.gz': other });
    await expect(listSegments({ labels })).rejects.toThrow(/mask b\.nii\.gz lies on another grid \(6×5×3\) than a\.nii\.gz \(6×5×4\)/);
  });

  it('names the mask a file that is not a volume comes from, and reads MetaImage masks too', async () => {
    const bad = maskFolder({ 'a.nii.gz': mask(() => true), 'b.nii': new TextEncoder().encode('not a volume') });
    await expect(listSegments({ labels: bad })).rejects.toThrow(/^mask b\.nii: /);
    const mha = (inside: (n: number) => boolean) =>
      mhaBytes(
        { ObjectType: 'Image', NDims: '3', DimSize: dims.join(' '), ElementType: 'MET_UCHAR', ElementSpacing: '1 1 1' },
        Uint8Array.from({ length: count }, (_, n) => (inside(n) ? 1 : 0)),
      );
    const { segments, notes } = await listSegments({
      labels: maskFolder({ 'one.mha': mha((n) => n < 10), 'two.mha': mha((n) => n >= 100) }),
    });
    expect(segments.map((s) => [s.name, s.voxels])).toEqual([
      ['one', 10],
      ['two', 20],
    ]);
    expect(notes.join()).not.toMatch(/more than one mask/);
  });
});
