import { describe, expect, it } from 'vitest';
import { labelBricks, labelOccupancy, MAX_BRICK_SEGMENTS } from '../../../site/src/raycaster/label-bricks';
import { buildTfTables } from '../../../site/src/raycaster/tf-tables';
import { brickRanges } from '../../../site/src/raycaster/occupancy';

const dims: [number, number, number] = [12, 8, 4];
/** Code 1 in voxel (1, 1, 1), code 3 in voxel (4, 0, 0) (on a brick border), code 2 nowhere. */
function codes(): Uint8Array {
  const c = new Uint8Array(12 * 8 * 4);
  c[1 + 12 * (1 + 8 * 1)] = 1;
  c[4] = 3;
  return c;
}

describe('the bricks a segmentation occupies', () => {
  it('marks each brick that sees a segment voxel (its own, and a neighbour at a border), per segment', () => {
    const bricks = labelBricks(codes(), dims, 4, 3);
    expect(bricks.counts).toEqual([3, 2, 1]);
    const on = (shown: boolean[]) => [...labelOccupancy(bricks, shown)];
    expect(on([true, false, false])).toEqual([1, 0, 0, 0, 0, 0]);
    // Voxel x = 4 is the first of brick 1 and in brick 0's apron.
    expect(on([false, false, true])).toEqual([1, 1, 0, 0, 0, 0]);
    expect(on([false, true, false])).toEqual([0, 0, 0, 0, 0, 0]);
  });

  it('keeps one bit, "some segment", above the per-segment limit', () => {
    const bricks = labelBricks(codes(), dims, 4, MAX_BRICK_SEGMENTS + 1);
    expect(bricks.any).toBe(true);
    expect([...labelOccupancy(bricks, [false, true])]).toEqual([1, 1, 0, 0, 0, 0]);
    expect([...labelOccupancy(bricks, [false, false])]).toEqual([0, 0, 0, 0, 0, 0]);
  });

  it('adds them to what the transfer function occupies, or (the study hidden) stands alone', () => {
    const volume = { dims, domain: { min: 0, max: 1 }, sixteenBit: false };
    const ranges = brickRanges({ dims, codes: new Uint8Array(12 * 8 * 4) }, 4);
    // A TF that shows only high values: nothing of this all-zero volume.
    const tf = [
      { value: 0.9, r: 1, g: 1, b: 1, a: 0 },
      { value: 1, r: 1, g: 1, b: 1, a: 1 },
    ];
    const flags = labelOccupancy(labelBricks(codes(), dims, 4, 3), [true, false, true]);
    expect(buildTfTables(tf, volume, 1, ranges).occupied).toBeNull();
    const withLabels = buildTfTables(tf, volume, 1, ranges, { flags, alone: false });
    expect([...withLabels.distance].slice(0, 2)).toEqual([0, 0]);
    expect(withLabels.occupied).not.toBeNull();
    // The segments alone: only their bricks, whatever the TF shows.
    const everything = [
      { value: 0, r: 1, g: 1, b: 1, a: 1 },
      { value: 1, r: 1, g: 1, b: 1, a: 1 },
    ];
    expect([...buildTfTables(everything, volume, 1, ranges, { flags, alone: true }).distance]).toEqual([0, 0, 1, 1, 1, 1]);
  });
});
