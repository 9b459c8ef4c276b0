import { describe, expect, it } from 'vitest';
import { brickRanges, emptyDistance, occupancy, occupiedBox, BRICK } from '../../../site/src/raycaster/occupancy';
import { DEFAULT_PARAMS } from '../../../site/src/raycaster/render-params';
import { clippedRange } from '../../../site/src/raycaster/ray-box';
import { sampleTable } from '../../../site/src/raycaster/transfer-function';
import { sampleTrilinear, syntheticVolume } from '../../../site/src/raycaster/volume-data';

const clip = DEFAULT_PARAMS.clip;

describe('ray and box', () => {
  it('finds entry and exit of the volume box', () => {
    expect(clippedRange([-10, 5, 5], [1, 0, 0], [20, 10, 10], clip)).toEqual([10, 30]);
    expect(clippedRange([-10, 50, 5], [1, 0, 0], [20, 10, 10], clip)).toBeNull();
  });

  it('narrows to the clip box and to the kept side of the clip plane', () => {
    expect(clippedRange([-10, 5, 5], [1, 0, 0], [20, 10, 10], { ...clip, min: [0.25, 0, 0], max: [0.75, 1, 1] })).toEqual([15, 25]);
    // Keep x / 20 <= 0.5: the ray runs from the entry at x = 0 to the plane at x = 10.
    expect(clippedRange([-10, 5, 5], [1, 0, 0], [20, 10, 10], { ...clip, plane: { normal: [1, 0, 0], distance: 0.5 } })).toEqual([10, 20]);
    expect(clippedRange([-10, 5, 5], [1, 0, 0], [20, 10, 10], { ...clip, plane: { normal: [-1, 0, 0], distance: -0.5 } })).toEqual([20, 30]);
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
    const ranges = brickRanges(volume);
    expect(ranges.counts).toEqual([2, 1, 1]);
    // The bright voxel is the first of brick 1 but lies in brick 0's apron.
    expect(Array.from(ranges.max)).toEqual([200, 200]);
    expect(Array.from(ranges.min)).toEqual([0, 0]);
  });

  it('marks bricks empty only when the TF is transparent over their whole range', () => {
    const volume = syntheticVolume([3 * BRICK, BRICK, BRICK], [1, 1, 1], 255, (x) => (x >= 2 * BRICK + 2 ? 250 : 10));
    const tf = sampleTable([{ value: 0, r: 1, g: 1, b: 1, a: 0 }, { value: 0.5, r: 1, g: 1, b: 1, a: 0 }, { value: 1, r: 1, g: 1, b: 1, a: 1 }], { min: 0, max: 1 });
    expect(Array.from(occupancy(brickRanges(volume), tf, 255))).toEqual([0, 0, 1]);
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
    const box = occupiedBox(flags, counts, dims);
    expect(box).toEqual({ min: [BRICK / dims[0], 0, BRICK / dims[2]], max: [1, 1, 1] });
    const one = new Uint8Array(12);
    one[0] = 1;
    expect(occupiedBox(one, counts, dims)).toEqual({ min: [0, 0, 0], max: [BRICK / dims[0], BRICK / dims[1], BRICK / dims[2]] });
  });

  it('is null when nothing can show', () => {
    expect(occupiedBox(new Uint8Array(8), [2, 2, 2], [16, 16, 16])).toBeNull();
  });
});
