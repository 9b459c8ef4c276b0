import type { Box } from './frame-plan';
import { emptyDistance, occupancy, occupiedBox, occupiedFaces, type BrickRanges } from './occupancy';
import { postClassTable, preintegrationTable } from './preintegration';
import { sampleTable, TABLE_SIZE, type TransferFunction, type ValueDomain } from './transfer-function';

/** What a transfer function becomes for one volume and step: the tables and the occupancy the GPU gets. */
export interface TfTables {
  tf: Float32Array;
  preintegrated: Float32Array;
  post: Float32Array;
  /** Normalised values outside which the TF has no opacity (one entry of margin for filtering); [2, -1] when none has any. */
  visible: [number, number];
  /** Per brick: the Chebyshev distance to the nearest occupied brick (0 when occupied). */
  distance: Uint8Array;
  occupied: Box;
  /** The faces between occupied and empty bricks (empty when there are too many to be worth rasterising). */
  faces: Float32Array;
}

/** The normalised range where a sampled TF table has opacity, with one entry of margin. */
export function visibleRange(tfTable: Float32Array, n = TABLE_SIZE): [number, number] {
  let first = -1;
  let last = -1;
  for (let i = 0; i < n; i++) {
    if (tfTable[4 * i + 3]! > 0) {
      if (first < 0) first = i;
      last = i;
    }
  }
  return first < 0 ? [2, -1] : [Math.max(0, first - 1) / (n - 1), Math.min(n - 1, last + 1) / (n - 1)];
}

/**
 * Bricks a segmentation shown in the 3D view occupies (label-bricks.ts): they are occupied
 * whatever the TF says; with `alone` (the study hidden around the segments), only they are.
 */
export interface LabelOccupancy {
  flags: Uint8Array;
  alone: boolean;
}

/** Samples the TF over the volume's range, pre-integrates it for the step and classifies the bricks (with a segmentation's, when shown). Pure. */
export function buildTfTables(
  tf: TransferFunction,
  volume: { dims: [number, number, number]; domain: ValueDomain; sixteenBit: boolean },
  stepVoxels: number,
  ranges: BrickRanges,
  labels: LabelOccupancy | null = null,
): TfTables {
  const table = sampleTable(tf, volume.domain);
  const flags = labels?.alone ? labels.flags.slice() : occupancy(ranges, table, volume.sixteenBit ? 65535 : 255);
  if (labels && !labels.alone) for (let b = 0; b < flags.length; b++) flags[b] = flags[b]! | labels.flags[b]!;
  return {
    tf: table,
    preintegrated: preintegrationTable(table, stepVoxels),
    post: postClassTable(table, stepVoxels),
    visible: visibleRange(table),
    distance: emptyDistance(flags, ranges.counts),
    occupied: occupiedBox(flags, ranges.counts, volume.dims, ranges.size),
    faces: occupiedFaces(flags, ranges.counts, volume.dims, ranges.size) ?? new Float32Array(0),
  };
}
