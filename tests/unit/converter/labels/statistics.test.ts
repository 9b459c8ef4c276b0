import { describe, expect, it } from 'vitest';
import { measureSegments, voxelMl } from '../../../../converter/labels/statistics';
import type { Affine } from '../../../../converter/volume';

const affine: Affine = [
  [-0.8, 0, 0.1, 100],
  [0, 0.9, 0, -50],
  [0, 0.05, 2.5, 20],
  [0, 0, 0, 1],
];

describe('segment statistics', () => {
  it('counts, measures and averages each segment as a brute-force pass over its voxels does', () => {
    const dims: [number, number, number] = [11, 8, 6];
    const n = 11 * 8 * 6;
    let seed = 7;
    const random = () => (seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31;
    const codes = Uint8Array.from({ length: n }, () => Math.floor(random() * 4));
    codes.fill(0, 0, n).set([2], 100); // code 3 absent, code 2 a single voxel, code 1 nowhere
    for (let i = 200; i < 400; i++) codes[i] = i % 3 === 0 ? 1 : 0;
    const data = Int16Array.from({ length: n }, () => Math.floor(random() * 4000) - 1000);
    const [m1, m2, m3] = measureSegments(codes, dims, affine, 3, { data, slope: 0.5, intercept: -1024 });
    const voxel = Math.abs(-0.8 * (0.9 * 2.5 - 0) - 0 + 0.1 * (0 * 0.05 - 0.9 * 0)) / 1000;
    expect(voxelMl(affine)).toBeCloseTo(voxel, 12);

    const members = [...codes.keys()].filter((i) => codes[i] === 1);
    expect(m1!.voxels).toBe(members.length);
    expect(m1!.volumeMl).toBeCloseTo(members.length * voxel, 12);
    const physical = members.map((i) => data[i]! * 0.5 - 1024);
    const mean = physical.reduce((a, b) => a + b, 0) / physical.length;
    const sd = Math.sqrt(physical.reduce((a, b) => a + (b - mean) ** 2, 0) / (physical.length - 1));
    expect(m1!.mean!).toBeCloseTo(mean, 9);
    expect(m1!.sd!).toBeCloseTo(sd, 9);
    const ijk = (i: number) => [i % 11, Math.floor(i / 11) % 8, Math.floor(i / 88)];
    const world = (p: number[]) =>
      [0, 1, 2].map((r) => affine[r]![0]! * p[0]! + affine[r]![1]! * p[1]! + affine[r]![2]! * p[2]! + affine[r]![3]!);
    const centroid = [0, 1, 2].map((r) => members.reduce((s, i) => s + world(ijk(i))[r]!, 0) / members.length);
    for (let r = 0; r < 3; r++) expect(m1!.centroidRas![r]!).toBeCloseTo(centroid[r]!, 9);
    // The box holds every member's voxel corners, and is no larger.
    const corners = members.flatMap((i) =>
      [0, 1, 2, 3, 4, 5, 6, 7].map((c) => world(ijk(i).map((v, a) => v + ((c >> a) & 1 ? 0.5 : -0.5)))),
    );
    for (let r = 0; r < 3; r++) {
      expect(m1!.box!.min[r]!).toBeCloseTo(Math.min(...corners.map((p) => p[r]!)), 9);
      expect(m1!.box!.max[r]!).toBeCloseTo(Math.max(...corners.map((p) => p[r]!)), 9);
    }
    expect(m2).toMatchObject({ voxels: 1, sd: 0, mean: data[100]! * 0.5 - 1024 });
    expect(m3).toEqual({ voxels: 0, volumeMl: 0, centroidRas: null, box: null, mean: null, sd: null });
  });

  it('keeps the digits of a small spread over large values', () => {
    const data = Float64Array.from([1e9 + 1, 1e9 + 2, 1e9 + 3]);
    const [m] = measureSegments(Uint8Array.from([1, 1, 1]), [3, 1, 1], affine, 1, { data, slope: 1, intercept: 0 });
    expect(m!.mean).toBe(1e9 + 2);
    expect(m!.sd).toBeCloseTo(1, 12);
  });

  it('gives no mean or SD without a study', () => {
    const [m] = measureSegments(Uint8Array.from([1, 0]), [2, 1, 1], affine, 1, null);
    expect(m).toMatchObject({ voxels: 1, mean: null, sd: null });
  });
});
