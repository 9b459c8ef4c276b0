import { describe, expect, it } from 'vitest';
import { composeAffine, invertAffine, resampleNearest, sameGrid, type Grid } from '../../../../converter/labels/grid';
import type { Affine } from '../../../../converter/volume';

const oblique: Affine = [
  [0.9, 0.2, 0.05, -12.5],
  [-0.15, 1.1, 0.1, 30.25],
  [0.02, -0.1, 2.0, -7],
  [0, 0, 0, 1],
];

describe('label grids', () => {
  it('inverts an affine in float64', () => {
    const identity = composeAffine(invertAffine(oblique), oblique);
    for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) expect(identity[r]![c]!).toBeCloseTo(r === c ? 1 : 0, 12);
  });

  it('knows one grid from a grid shifted by a fraction of a voxel', () => {
    const a: Grid = { dims: [10, 10, 10], affine: oblique };
    expect(sameGrid(a, { dims: [10, 10, 10], affine: oblique.map((row) => [...row]) as Affine })).toBe(true);
    const shifted = oblique.map((row, r) => (r === 0 ? [...row.slice(0, 3), row[3]! + 0.01] : [...row])) as Affine;
    expect(sameGrid(a, { dims: [10, 10, 10], affine: shifted })).toBe(false);
    expect(sameGrid(a, { dims: [10, 10, 11], affine: oblique })).toBe(false);
  });

  it('samples the nearest label voxel at each study voxel centre, as brute force does', () => {
    const from: Grid = { dims: [9, 7, 5], affine: oblique };
    const codes = Uint8Array.from({ length: 9 * 7 * 5 }, (_, i) => (i * 7) % 11);
    const to: Grid = {
      dims: [12, 10, 6],
      affine: [
        [0.7, 0, 0, -14],
        [0, 0.8, 0, 28],
        [0, 0, 1.7, -8],
        [0, 0, 0, 1],
      ],
    };
    const { codes: out, inside } = resampleNearest(codes, from, to);
    const back = invertAffine(from.affine);
    let expectedInside = 0;
    for (let k = 0; k < 6; k++)
      for (let j = 0; j < 10; j++)
        for (let i = 0; i < 12; i++) {
          const world = [0, 1, 2].map((r) => to.affine[r]![0]! * i + to.affine[r]![1]! * j + to.affine[r]![2]! * k + to.affine[r]![3]!);
          const ijk = [0, 1, 2].map((r) =>
            Math.round(back[r]![0]! * world[0]! + back[r]![1]! * world[1]! + back[r]![2]! * world[2]! + back[r]![3]!),
          );
          const within = ijk.every((v, a) => v >= 0 && v < from.dims[a]!);
          if (within) expectedInside++;
          const expected = within ? codes[ijk[0]! + 9 * (ijk[1]! + 7 * ijk[2]!)]! : 0;
          expect(out[i + 12 * (j + 10 * k)], `voxel ${i},${j},${k}`).toBe(expected);
        }
    expect(inside).toBe(expectedInside);
    expect(inside).toBeGreaterThan(0);
    expect(inside).toBeLessThan(12 * 10 * 6);
  });

  it('refuses a label map that does not overlap the study, saying where each lies', () => {
    const from: Grid = {
      dims: [4, 4, 4],
      affine: [
        [1, 0, 0, 500],
        [0, 1, 0, 0],
        [0, 0, 1, 0],
        [0, 0, 0, 1],
      ],
    };
    const to: Grid = {
      dims: [4, 4, 4],
      affine: [
        [1, 0, 0, 0],
        [0, 1, 0, 0],
        [0, 0, 1, 0],
        [0, 0, 0, 1],
      ],
    };
    expect(() => resampleNearest(new Uint8Array(64).fill(1), from, to)).toThrow(/does not overlap the study: it covers R 499\.5\.\.503\.5/);
  });
});
