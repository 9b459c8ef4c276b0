import { describe, expect, it } from 'vitest';
import {
  brickRanges,
  brickSize,
  emptyDistance,
  MAX_BRICKS,
  occupancy,
  occupiedBox,
  occupiedFaces,
} from '../../../site/src/raycaster/occupancy';
import { DEFAULT_PARAMS } from '../../../site/src/raycaster/render-params';
import { clippedRange } from '../../../site/src/raycaster/ray-box';
import { sampleTable } from '../../../site/src/raycaster/transfer-function';
import { sampleTrilinear, syntheticVolume } from '../../../site/src/raycaster/volume-data';

const clip = DEFAULT_PARAMS.clip;
/** Voxels per brick side in these tests (small volumes get 4-voxel bricks). */
const BRICK = 4;

describe('ray and box', () => {
  it('finds entry and exit of the volume box', () => {
    expect(clippedRange([-10, 5, 5], [1, 0, 0], [20, 10, 10], clip)).toEqual([10, 30]);
    expect(clippedRange([-10, 50, 5], [1, 0, 0], [20, 10, 10], clip)).toBeNull();
  });

  it('narrows to the clip box and to the kept side of the clip plane', () => {
    expect(clippedRange([-10, 5, 5], [1, 0, 0], [20, 10, 10], { ...clip, min: [0.25, 0, 0], max: [0.75, 1, 1] })).toEqual([15, 25]);
    // Keep x / 20 <= 0.5: the ray runs from the entry at x = 0 to the plane at x = 10.
    expect(clippedRange([-10, 5, 5], [1, 0, 0], [20, 10, 10], { ...clip, plane: { normal: [1, 0, 0], distance: 0.5 } })).toEqual([10, 20]);
    expect(clippedRange([-10, 5, 5], [1, 0, 0], [20, 10, 10], { ...clip, plane: { normal: [-1, 0, 0], distance: -0.5 } })).toEqual([
      20, 30,
    ]);
  });
});

describe('trilinear sampling', () => {
  it('hits voxel values at voxel centres and interpolates between them, clamped at the edges', () => {
    const volume = syntheticVolume([2, 1, 1], [1, 1, 1], 255, (x) => (x === 0 ? 0 : 255));
    expect(sampleTrilinear(volume, 0.25, 0.5, 0.5)).toBe(0);
    expect(sampleTrilinear(volume, 0.5, 0.5, 0.5)).toBeCloseTo(0.5, 9);
    expect(sampleTrilinear(volume, 1, 0.5, 0.5)).toBe(1);
    expect(sampleTrilinear(volume, -3, 0.5, 0.5)).toBe(0);
  });
});

describe('occupancy bricks', () => {
  it('include the one-voxel apron that trilinear samples can reach', () => {
    const volume = syntheticVolume([2 * BRICK, BRICK, BRICK], [1, 1, 1], 255, (x) => (x === BRICK ? 200 : 0));
    const ranges = brickRanges(volume, BRICK);
    expect(ranges.counts).toEqual([2, 1, 1]);
    // The bright voxel is the first of brick 1 but lies in brick 0's apron.
    expect(Array.from(ranges.max)).toEqual([200, 200]);
    expect(Array.from(ranges.min)).toEqual([0, 0]);
  });

  it('reads each voxel into every brick whose span reaches it, as a scan of each brick finds', () => {
    // Odd sizes, so the last bricks overhang the volume; two brick sizes.
    let seed = 7;
    const volume = syntheticVolume([13, 10, 7], [1, 1, 1], 65535, () => (seed = (seed * 48271) % 2147483647) % 65536);
    for (const size of [4, 8]) {
      const ranges = brickRanges(volume, size);
      const [cx, cy, cz] = ranges.counts;
      expect(ranges.counts).toEqual([Math.ceil(13 / size), Math.ceil(10 / size), Math.ceil(7 / size)]);
      const span = (b: number, n: number) => [Math.max(0, b * size - 1), Math.min(n - 1, b * size + size)] as const;
      for (let bz = 0; bz < cz; bz++)
        for (let by = 0; by < cy; by++)
          for (let bx = 0; bx < cx; bx++) {
            let lo = 65535;
            let hi = 0;
            const [x0, x1] = span(bx, 13);
            const [y0, y1] = span(by, 10);
            const [z0, z1] = span(bz, 7);
            for (let z = z0; z <= z1; z++)
              for (let y = y0; y <= y1; y++)
                for (let x = x0; x <= x1; x++) {
                  const v = volume.codes[x + 13 * (y + 10 * z)]!;
                  lo = Math.min(lo, v);
                  hi = Math.max(hi, v);
                }
            const b = bx + cx * (by + cy * bz);
            expect([ranges.min[b], ranges.max[b]]).toEqual([lo, hi]);
          }
    }
  });

  it('uses 4-voxel bricks unless the grid would grow past its cap', () => {
    expect(brickSize([181, 217, 181])).toBe(4);
    expect(brickSize([256, 256, 256])).toBe(4);
    expect(brickSize([512, 512, 300])).toBe(8);
    expect(brickSize([2048, 2048, 64])).toBe(16);
    for (const dims of [
      [257, 256, 256],
      [512, 512, 512],
      [1024, 1024, 1024],
    ] as const) {
      const size = brickSize([...dims]);
      expect(Math.ceil(dims[0] / size) * Math.ceil(dims[1] / size) * Math.ceil(dims[2] / size)).toBeLessThanOrEqual(MAX_BRICKS);
    }
  });

  it('marks bricks empty only when the TF is transparent over their whole range', () => {
    const volume = syntheticVolume([3 * BRICK, BRICK, BRICK], [1, 1, 1], 255, (x) => (x >= 2 * BRICK + 2 ? 250 : 10));
    const tf = sampleTable(
      [
        { value: 0, r: 1, g: 1, b: 1, a: 0 },
        { value: 0.5, r: 1, g: 1, b: 1, a: 0 },
        { value: 1, r: 1, g: 1, b: 1, a: 1 },
      ],
      { min: 0, max: 1 },
    );
    expect(Array.from(occupancy(brickRanges(volume, BRICK), tf, 255))).toEqual([0, 0, 1]);
  });
});

describe('empty distances', () => {
  it('count bricks to the nearest visible one, as a king moves', () => {
    const flags = new Uint8Array(7 * 3 * 1);
    flags[0] = 1; // brick (0, 0, 0)
    const distance = emptyDistance(flags, [7, 3, 1]);
    expect(distance[0]).toBe(0);
    expect(distance[1]).toBe(1);
    expect(distance[6 + 7 * 2]).toBe(6);
    expect(distance[2 + 7 * 2]).toBe(2);
  });

  it('stay at the maximum when nothing is visible', () => {
    expect(Array.from(emptyDistance(new Uint8Array(4), [2, 2, 1]))).toEqual([255, 255, 255, 255]);
  });
});

describe('occupied box', () => {
  it('bounds the visible bricks in texture space, clamped where the grid overhangs the volume', () => {
    const counts: [number, number, number] = [3, 2, 2];
    const flags = new Uint8Array(12);
    flags[1 + 3 * (0 + 2 * 1)] = 1; // brick (1, 0, 1)
    flags[2 + 3 * (1 + 2 * 1)] = 1; // brick (2, 1, 1)
    // 2.5, 2 and 1.25 bricks along the axes: the last x and z bricks overhang the volume.
    const dims: [number, number, number] = [(5 * BRICK) / 2, 2 * BRICK, (5 * BRICK) / 4];
    const box = occupiedBox(flags, counts, dims, BRICK);
    expect(box).toEqual({ min: [BRICK / dims[0], 0, BRICK / dims[2]], max: [1, 1, 1] });
    const one = new Uint8Array(12);
    one[0] = 1;
    expect(occupiedBox(one, counts, dims, BRICK)).toEqual({ min: [0, 0, 0], max: [BRICK / dims[0], BRICK / dims[1], BRICK / dims[2]] });
  });

  it('is null when nothing can show', () => {
    expect(occupiedBox(new Uint8Array(8), [2, 2, 2], [16, 16, 16], 8)).toBeNull();
  });
});

describe('occupied faces', () => {
  /** The triangles as [a, b, c] corner triples. */
  const triangles = (faces: Float32Array) =>
    Array.from({ length: faces.length / 9 }, (_, t) => [0, 1, 2].map((v) => Array.from(faces.subarray(9 * t + 3 * v, 9 * t + 3 * v + 3))));

  it('wrap a lone brick in twelve triangles, each wound counter-clockwise seen from outside', () => {
    const flags = new Uint8Array(27);
    flags[13] = 1; // the middle brick of 3 × 3 × 3
    const dims: [number, number, number] = [3 * BRICK, 3 * BRICK, 3 * BRICK];
    const tris = triangles(occupiedFaces(flags, [3, 3, 3], dims, BRICK)!);
    expect(tris).toHaveLength(12);
    for (const [a, b, c] of tris) {
      const u = [0, 1, 2].map((i) => b![i]! - a![i]!);
      const v = [0, 1, 2].map((i) => c![i]! - a![i]!);
      const normal = [u[1]! * v[2]! - u[2]! * v[1]!, u[2]! * v[0]! - u[0]! * v[2]!, u[0]! * v[1]! - u[1]! * v[0]!];
      const outward = [0, 1, 2].map((i) => (a![i]! + b![i]! + c![i]!) / 3 - 0.5);
      expect(normal.reduce((sum, n, i) => sum + n * outward[i]!, 0)).toBeGreaterThan(0);
      for (const p of [a!, b!, c!]) for (const x of p) expect([1 / 3, 2 / 3]).toContain(Math.round(x * 3) / 3);
    }
  });

  it('form a closed surface with consistent winding around any set of bricks, clamped to the volume', () => {
    const counts: [number, number, number] = [5, 4, 3];
    const dims: [number, number, number] = [5 * BRICK - 2, 4 * BRICK, 3 * BRICK - 1];
    let seed = 7;
    const flags = Uint8Array.from({ length: 60 }, () => ((seed = (seed * 16807) % 2147483647) % 3 === 0 ? 1 : 0));
    const tris = triangles(occupiedFaces(flags, counts, dims, BRICK)!);
    // Every edge a → b is matched by an edge b → a: no hole, no face turned the wrong way.
    const edges = new Map<string, number>();
    const key = (p: number[], q: number[]) => `${p.join()}>${q.join()}`;
    for (const [a, b, c] of tris)
      for (const [p, q] of [
        [a!, b!],
        [b!, c!],
        [c!, a!],
      ])
        edges.set(key(p!, q!), (edges.get(key(p!, q!)) ?? 0) + 1);
    for (const [edge, n] of edges) {
      const [p, q] = edge.split('>');
      expect(edges.get(`${q}>${p}`), edge).toBe(n);
    }
    expect(tris.length).toBeGreaterThan(12);
    for (const t of tris) for (const p of t) for (const x of p) expect(x).toBeLessThanOrEqual(1);
    // Two neighbours share no face: 10 faces, not 12.
    const pair = new Uint8Array(60);
    pair[0] = pair[1] = 1;
    expect(triangles(occupiedFaces(pair, counts, dims, BRICK)!)).toHaveLength(20);
    expect(occupiedFaces(new Uint8Array(60), counts, dims, BRICK)).toHaveLength(0);
    // Past the cap: none at all (the renderer then starts rays at the occupied box).
    expect(occupiedFaces(pair, counts, dims, BRICK, 10)).toHaveLength(10 * 6 * 3);
    expect(occupiedFaces(pair, counts, dims, BRICK, 9)).toBeNull();
  });
});
