import { existsSync, readdirSync, readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { readSegmentationManifest } from '../../../../contracts/segmentation-schema';
import { convert, listSegments } from '../../../../scripts/make-montage/convert';
import { decodeCodes, decodeLabels } from '../../../../scripts/lib/montage-codes';
import { niftiBytes } from '../fixtures';
import { scratch } from '../helpers';

const file = scratch();
const text = (s: string) => new TextEncoder().encode(s);

/** A study whose value tells its voxel (i + 100 j + 10000 k, int32), on an identity grid. */
function study(dims: [number, number, number]) {
  const data = Int32Array.from({ length: dims[0] * dims[1] * dims[2] }, (_, n) => {
    const i = n % dims[0];
    const j = Math.floor(n / dims[0]) % dims[1];
    return i + 100 * j + 10000 * Math.floor(n / (dims[0] * dims[1]));
  });
  return file('study.nii', niftiBytes({ dims, datatype: 8, data }));
}

/** A label at every voxel of an x-slab: value 20 for x < 3, value 7 for x ≥ nx - 2, else 0. */
const slabLabel = (i: number, nx: number) => (i < 3 ? 20 : i >= nx - 2 ? 7 : 0);

describe('label maps converted with their study', () => {
  it('puts a label map stored in another axis order on the study grid, voxel for voxel, with names and statistics', async () => {
    const dims: [number, number, number] = [8, 6, 5];
    // The label map stores x backwards (its first voxel is the study's last in x), and says so in its sform.
    const data = Uint8Array.from({ length: 240 }, (_, n) => slabLabel(dims[0] - 1 - (n % 8), 8));
    const labels = file(
      'labels.nii',
      niftiBytes({
        dims,
        datatype: 2,
        data,
        qform: null,
        sform: [
          [-1, 0, 0, 7],
          [0, 1, 0, 0],
          [0, 0, 1, 0],
        ],
      }),
    );
    const names = file('names.txt', text('7 right_edge 10 20 30 255\n20 left_edge 200 100 50 255\n'));
    const out = file('out');
    const { segmentations, notes } = await convert(study(dims), out, { bits: 16 }, [{ labels, names }]);
    expect(notes.join()).not.toMatch(/resampled/);
    const { manifest, codes } = decodeLabels(join(out, 'labels/1'));
    expect(readSegmentationManifest(manifest, dims)).toEqual(segmentations[0]);
    expect(manifest.encoding).toEqual({ kind: 'label8' });
    expect(manifest.segments.map((s) => [s.value, s.name, s.colour])).toEqual([
      [7, 'right_edge', [10, 20, 30]],
      [20, 'left_edge', [200, 100, 50]],
    ]);
    for (let n = 0; n < codes.length; n++) expect(codes[n], `voxel ${n}`).toBe({ 0: 0, 7: 1, 20: 2 }[slabLabel(n % 8, 8)]);
    const [right, left] = manifest.segments;
    expect(left).toMatchObject({ voxels: 3 * 6 * 5, volumeMl: 0.09, centroidRas: [1, 2.5, 2] });
    expect(left!.box).toEqual({ min: [-0.5, -0.5, -0.5], max: [2.5, 5.5, 4.5] });
    // Mean of i + 100 j + 10000 k over x 0..2: 1 + 250 + 20000.
    expect(left!.mean).toBeCloseTo(20251, 9);
    expect(right!.mean).toBeCloseTo(6.5 + 250 + 20000, 9);
  });

  it('samples a label map on a coarser grid onto the study, with a note', async () => {
    const dims: [number, number, number] = [8, 8, 4];
    // Half the resolution in x and y over the same box: voxel (a, b) covers study voxels 2a, 2a+1.
    const coarse = Uint8Array.from({ length: 4 * 4 * 4 }, (_, n) => (n % 4 === 1 ? 3 : 0));
    const labels = file(
      'coarse.nii',
      niftiBytes({
        dims: [4, 4, 4],
        datatype: 2,
        data: coarse,
        qform: null,
        sform: [
          [2, 0, 0, 0.5],
          [0, 2, 0, 0.5],
          [0, 0, 1, 0],
        ],
      }),
    );
    const out = file('out');
    const { segmentations } = await convert(study(dims), out, {}, [{ labels }]);
    expect(segmentations[0]!.notes.join()).toMatch(/lies on another grid: resampled \(nearest\) onto the study's 8×8×4/);
    const { codes } = decodeLabels(join(out, 'labels/1'));
    for (let n = 0; n < codes.length; n++) expect(codes[n]).toBe(n % 8 === 2 || n % 8 === 3 ? 1 : 0);
    expect(segmentations[0]!.segments[0]).toMatchObject({ value: 3, name: 'Segment 3', voxels: 2 * 8 * 4 });
  });

  it('keeps 16-bit codes for more than 255 segments', async () => {
    const dims: [number, number, number] = [20, 20, 1];
    const labels = file('many.nii', niftiBytes({ dims, datatype: 512, data: Uint16Array.from({ length: 400 }, (_, n) => n * 3) }));
    const out = file('out');
    await convert(study(dims), out, {}, [{ labels }]);
    const { manifest, codes } = decodeLabels(join(out, 'labels/1'));
    expect(manifest.encoding.kind).toBe('label16');
    expect(manifest.segments).toHaveLength(399);
    expect([...codes]).toEqual(Array.from({ length: 400 }, (_, n) => n));
    expect(manifest.segments[398]!.value).toBe(399 * 3);
  });

  it('reduces labels with the study (--max-dim) by the most frequent label, measuring them at full resolution', async () => {
    const dims: [number, number, number] = [12, 12, 12];
    const data = Uint8Array.from({ length: 12 ** 3 }, (_, n) => ((n % 12) % 5 === 0 ? 4 : n % 12 < 6 ? 9 : 0));
    const labels = file('labels.nii', niftiBytes({ dims, datatype: 2, data }));
    const out = file('out');
    const { manifest, segmentations } = await convert(study(dims), out, { maxDim: 5 }, [{ labels }]);
    expect(manifest.dims).toEqual([5, 5, 5]);
    const { manifest: seg, codes } = decodeLabels(join(out, 'labels/1'));
    expect(seg.dims).toEqual([5, 5, 5]);
    expect(new Set(codes)).toEqual(new Set([0, 1, 2]));
    expect(seg.notes.join()).toMatch(/reduced to 5×5×5 by the most frequent label/);
    expect(segmentations[0]!.segments.map((s) => s.voxels)).toEqual([
      data.filter((v) => v === 4).length,
      data.filter((v) => v === 9).length,
    ]);
    expect(decodeCodes(out).codes).toHaveLength(125);
  });

  it('refuses a label map that does not overlap the study and writes nothing', async () => {
    const labels = file(
      'far.nii',
      niftiBytes({ dims: [4, 4, 4], datatype: 2, data: new Uint8Array(64).fill(1), qform: { b: 0, c: 0, d: 0, offset: [900, 0, 0] } }),
    );
    const out = file('out');
    await expect(convert(study([4, 4, 4]), out, {}, [{ labels }])).rejects.toThrow(/does not overlap the study/);
    expect(existsSync(out)).toBe(false);
    expect(readdirSync(dirname(out)).filter((n) => n.includes('partial'))).toEqual([]);
  });

  it('refuses intensities given as labels, and a names file it cannot read', async () => {
    const floats = file('float.nii', niftiBytes({ dims: [2, 1, 1], datatype: 16, data: Float32Array.from([0, 0.25]) }));
    await expect(convert(study([2, 1, 1]), file('out'), {}, [{ labels: floats }])).rejects.toThrow(/0\.25, which is not an integer label/);
    const labels = file('ok.nii', niftiBytes({ dims: [2, 1, 1], datatype: 2, data: Uint8Array.from([0, 1]) }));
    await expect(convert(study([2, 1, 1]), file('out'), {}, [{ labels, names: file('missing.txt') }])).rejects.toThrow(/does not exist/);
  });

  it("lists segments on the label map's own grid, or on a study's", async () => {
    const dims: [number, number, number] = [8, 6, 5];
    const labels = file(
      'labels.nii',
      niftiBytes({ dims, datatype: 2, data: Uint8Array.from({ length: 240 }, (_, n) => slabLabel(n % 8, 8)) }),
    );
    const own = await listSegments({ labels });
    expect(own.segments.map((s) => [s.value, s.voxels, s.mean])).toEqual([
      [7, 60, null],
      [20, 90, null],
    ]);
    const placed = await listSegments({ labels }, study(dims));
    expect(placed.segments[1]!.mean).toBeCloseTo(20251, 9);
    expect(placed.segments[1]!.centroidRas).toEqual([1, 2.5, 2]);
  });

  it('keeps nothing of the source header in the segmentation manifest', async () => {
    const dims: [number, number, number] = [4, 4, 2];
    const labels = file(
      'labels.nii',
      niftiBytes({ dims, datatype: 2, data: new Uint8Array(32).fill(1), descrip: 'Patient DOE^JANE 1970-01-01' }),
    );
    const out = file('out');
    await convert(study(dims), out, {}, [{ labels }]);
    const raw = readFileSync(join(out, 'labels/1/manifest.json'), 'utf8');
    expect(raw).not.toMatch(/DOE|JANE|1970/);
    expect(Object.keys(JSON.parse(raw)).sort()).toEqual([
      'dims',
      'encoding',
      'format',
      'notes',
      'pages',
      'segments',
      'source',
      'unit',
      'version',
    ]);
  });
});
