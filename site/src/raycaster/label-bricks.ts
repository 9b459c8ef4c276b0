/**
 * Which bricks of the volume's grid hold which segments, so that empty-space skipping can know the
 * segments shown in the 3D view: a brick holding a shown segment is never skipped. Pure. Bricks
 * are those of occupancy.ts (with its one voxel of apron each side, which only ever marks more).
 */
import type { Vec3 } from '../../../contracts/montage';

/** Up to this many segments, each brick keeps a bit per segment; above, one bit: "some segment". */
export const MAX_BRICK_SEGMENTS = 1024;

export interface LabelBricks {
  counts: Vec3;
  /** Bytes per brick of `present` (a bit per code from 1; with `any`, one byte). */
  stride: number;
  /** Above MAX_BRICK_SEGMENTS: a brick's byte says only that it holds some segment. */
  any: boolean;
  present: Uint8Array;
}

/** The segments each brick of `size` voxels holds (codes on the volume's grid, `segments` codes from 1). */
export function labelBricks(codes: ArrayLike<number>, dims: Vec3, size: number, segments: number): LabelBricks {
  const counts = dims.map((n) => Math.ceil(n / size)) as Vec3;
  const any = segments > MAX_BRICK_SEGMENTS;
  const stride = any ? 1 : Math.ceil(segments / 8);
  const present = new Uint8Array(counts[0] * counts[1] * counts[2] * stride);
  const [nx, ny, nz] = dims;
  // The bricks that see voxel i along an axis: its own, and a neighbour's apron at a brick border.
  const seen = (i: number, count: number): [number, number] => {
    const b = Math.floor(i / size);
    return [i % size === 0 && b > 0 ? b - 1 : b, i % size === size - 1 && b < count - 1 ? b + 1 : b];
  };
  let o = 0;
  for (let z = 0; z < nz; z++) {
    const [z0, z1] = seen(z, counts[2]);
    for (let y = 0; y < ny; y++) {
      const [y0, y1] = seen(y, counts[1]);
      for (let x = 0; x < nx; x++, o++) {
        const code = codes[o]!;
        if (code === 0) continue;
        const [x0, x1] = seen(x, counts[0]);
        const byte = any ? 0 : (code - 1) >> 3;
        const bit = any ? 1 : 1 << ((code - 1) & 7);
        for (let bz = z0; bz <= z1; bz++)
          for (let by = y0; by <= y1; by++)
            for (let bx = x0; bx <= x1; bx++) present[(bx + counts[0] * (by + counts[1] * bz)) * stride + byte]! |= bit;
      }
    }
  }
  return { counts, stride, any, present };
}

/** 1 for bricks holding a shown segment (`shown[k]` for code k + 1), 0 for the others. */
export function labelOccupancy(bricks: LabelBricks, shown: readonly boolean[]): Uint8Array {
  const n = bricks.counts[0] * bricks.counts[1] * bricks.counts[2];
  const flags = new Uint8Array(n);
  if (bricks.any) {
    const someShown = shown.some(Boolean);
    for (let b = 0; b < n; b++) flags[b] = someShown && bricks.present[b] ? 1 : 0;
    return flags;
  }
  const mask = new Uint8Array(bricks.stride);
  shown.forEach((on, k) => {
    if (on) mask[k >> 3]! |= 1 << (k & 7);
  });
  for (let b = 0; b < n; b++) {
    for (let i = 0; i < bricks.stride; i++) {
      if (bricks.present[b * bricks.stride + i]! & mask[i]!) {
        flags[b] = 1;
        break;
      }
    }
  }
  return flags;
}
