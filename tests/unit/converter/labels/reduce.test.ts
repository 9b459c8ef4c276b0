import { describe, expect, it } from 'vitest';
import { factorSpans, modeSpans, reduceByFactor, reduceByMode } from '../../../../converter/labels/reduce';
import { downsample, downsampledDims } from '../../../../converter/resample';
import { diagonalAffine } from '../../../../converter/volume';

describe('labels on a coarser grid', () => {
  it('gives each coarse voxel the fine voxels whose centres lie inside it, every fine voxel once', () => {
    for (const [nIn, nOut] of [
      [10, 5],
      [11, 4],
      [7, 7],
      [512, 171],
    ] as const) {
      const spans = modeSpans(nIn, nOut);
      expect(spans[0]![0]).toBe(0);
      expect(spans.at(-1)![1]).toBe(nIn);
      for (let o = 1; o < nOut; o++) expect(spans[o]![0]).toBe(spans[o - 1]![1]);
      const scale = nIn / nOut;
      for (const [o, [first, end]] of spans.entries()) {
        for (let i = first; i < end; i++) {
          // Fine centre i in coarse coordinates, as downsample() places coarse centres.
          const at = (i + 0.5) / scale - 0.5;
          expect(Math.abs(at - o)).toBeLessThanOrEqual(0.5 + 1e-9);
        }
      }
    }
  });

  it('takes the most frequent code, never a value between two', () => {
    const dims: [number, number, number] = [4, 4, 2];
    const codes = new Uint8Array(32);
    // Block (0,0,0) of 2×2×2: three 5s, one 9, four 0s → 0; block (1,0,0): five 9s → 9.
    for (const [i, c] of [
      [0, 5],
      [1, 5],
      [4, 5],
      [5, 9],
    ] as const)
      codes[i] = c;
    for (const i of [2, 3, 6, 7, 18]) codes[i] = 9;
    const out = reduceByMode(codes, dims, [2, 2, 1], 9);
    expect([...out]).toEqual([0, 9, 0, 0]);
    for (const v of reduceByMode(
      Uint8Array.from({ length: 27 }, (_, i) => (i % 2) * 8),
      [3, 3, 3],
      [2, 2, 2],
      8,
    ))
      expect([0, 8]).toContain(v);
  });

  it('breaks a tie for a segment over the background, then for the lower code', () => {
    expect([...reduceByMode(Uint8Array.from([0, 3]), [2, 1, 1], [1, 1, 1], 3)]).toEqual([3]);
    expect([...reduceByMode(Uint8Array.from([4, 2]), [2, 1, 1], [1, 1, 1], 4)]).toEqual([2]);
  });

  it('lands on the grid downsample() makes for the grey volume', () => {
    const dims: [number, number, number] = [20, 12, 9];
    const target = downsampledDims(dims, 7);
    const grey = downsample(
      {
        dims,
        data: new Uint8Array(20 * 12 * 9),
        affine: diagonalAffine([1, 1, 1]),
        slope: 1,
        intercept: 0,
        unit: '',
        modality: 'OT',
        notes: [],
      },
      7,
    );
    expect(grey.dims).toEqual(target);
    // A label on one fine slab x ∈ [10, 20) is found in the coarse voxels whose centres lie over it.
    const codes = Uint8Array.from({ length: 20 * 12 * 9 }, (_, i) => (i % 20 >= 10 ? 1 : 0));
    const out = reduceByMode(codes, dims, target, 1);
    for (let x = 0; x < target[0]; x++) {
      const centre = grey.affine[0]![0]! * x + grey.affine[0]![3]!;
      expect(out[x], `coarse x ${x} at ${centre}`).toBe(centre >= 9.5 ? 1 : 0);
    }
  });
});

describe('labels on a box-filtered grid', () => {
  it('takes the most frequent code of each f×f×f block, partial blocks at the far edges included', () => {
    const dims: [number, number, number] = [5, 3, 1];
    // Blocks of 2 along x: [0,2) [2,4) [4,5); along y: [0,2) [2,3).
    const codes = Uint8Array.from([1, 1, 2, 0, 3, 1, 0, 2, 2, 3, 0, 2, 2, 2, 0]);
    expect(factorSpans(5, 2)).toEqual([
      [0, 2],
      [2, 4],
      [4, 5],
    ]);
    expect([...reduceByFactor(codes, dims, 2, 3)]).toEqual([1, 2, 3, 2, 2, 0]);
  });
});
