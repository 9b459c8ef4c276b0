import type { Orientation, Vec3 } from '../contracts/montage';
import type { Affine, Volume, VoxelArray } from './volume';

/** For each output axis (R, A, S): which input voxel axis feeds it, and whether it runs backwards. */
export interface AxisMap {
  source: [number, number, number];
  flip: [boolean, boolean, boolean];
}

/**
 * The closest canonical RAS+ axis order (nibabel's `as_closest_canonical`): each voxel axis goes to
 * the world axis its direction is nearest to, taken greedily from the strongest cosine, and is
 * flipped when it points toward L, P or I.
 */
export function closestCanonical(affine: Affine): AxisMap {
  const norm = [0, 1, 2].map((c) => Math.hypot(affine[0]![c]!, affine[1]![c]!, affine[2]![c]!));
  const cos = (r: number, c: number) => affine[r]![c]! / norm[c]!;
  const pairs: Array<[number, number, number]> = [];
  for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) pairs.push([Math.abs(cos(r, c)), r, c]);
  pairs.sort((a, b) => b[0] - a[0] || a[1] - b[1] || a[2] - b[2]);
  const source: [number, number, number] = [-1, -1, -1];
  const used = new Set<number>();
  for (const [, r, c] of pairs) {
    if (source[r] !== -1 || used.has(c)) continue;
    source[r] = c;
    used.add(c);
  }
  const flip = source.map((c, r) => cos(r, c) < 0) as [boolean, boolean, boolean];
  return { source, flip };
}

/** True when the map keeps every axis where it is. */
export function isIdentity(map: AxisMap): boolean {
  return map.source.every((c, r) => c === r) && map.flip.every((f) => !f);
}

/** The affine of the reoriented grid: output voxel → the same world point as its source voxel. */
export function reorientAffine(affine: Affine, dims: Vec3, map: AxisMap): Affine {
  const out: Affine = [
    [0, 0, 0, 0],
    [0, 0, 0, 0],
    [0, 0, 0, 0],
    [0, 0, 0, 1],
  ];
  for (let row = 0; row < 3; row++) {
    let origin = affine[row]![3]!;
    for (let r = 0; r < 3; r++) {
      const c = map.source[r]!;
      const sign = map.flip[r] ? -1 : 1;
      out[row]![r] = affine[row]![c]! * sign;
      if (map.flip[r]) origin += affine[row]![c]! * (dims[c]! - 1);
    }
    out[row]![3] = origin;
  }
  return out;
}

/** Permutes and flips the voxels into RAS+ order. Returns the volume itself when nothing moves. */
export function toClosestCanonical(volume: Volume): Volume {
  const map = closestCanonical(volume.affine);
  if (isIdentity(map)) return volume;
  const inDims = volume.dims;
  const outDims = map.source.map((c) => inDims[c]!) as Vec3;
  const inStride = [1, inDims[0], inDims[0] * inDims[1]];
  // For each output axis: the input offset of its first voxel and the step per output voxel.
  const step = [0, 1, 2].map((r) => (map.flip[r] ? -1 : 1) * inStride[map.source[r]!]!);
  let base = 0;
  for (let r = 0; r < 3; r++) if (map.flip[r]) base += (inDims[map.source[r]!]! - 1) * inStride[map.source[r]!]!;
  const src = volume.data;
  const dst = new (src.constructor as new (n: number) => VoxelArray)(src.length);
  const [nx, ny, nz] = outDims;
  const [sx, sy, sz] = step as [number, number, number];
  let o = 0;
  for (let z = 0; z < nz; z++) {
    for (let y = 0; y < ny; y++) {
      let i = base + z * sz + y * sy;
      for (let x = 0; x < nx; x++, i += sx) dst[o++] = src[i]!;
    }
  }
  return { ...volume, dims: outDims, data: dst, affine: reorientAffine(volume.affine, inDims, map) };
}

/** Spacing (column lengths), unit axis directions and origin of an affine, as the manifest states them. */
export function describeGeometry(affine: Affine): { spacing: Vec3; orientation: Orientation } {
  const spacing = [0, 1, 2].map((c) => Math.hypot(affine[0]![c]!, affine[1]![c]!, affine[2]![c]!)) as Vec3;
  const axes = [0, 1, 2].map((c) => [0, 1, 2].map((r) => round(affine[r]![c]! / spacing[c]!, 9)) as Vec3) as [Vec3, Vec3, Vec3];
  const origin = [0, 1, 2].map((r) => round(affine[r]![3]!, 6)) as Vec3;
  return { spacing: spacing.map((s) => round(s, 6)) as Vec3, orientation: { frame: 'RAS', axes, origin } };
}

function round(value: number, digits: number): number {
  const f = 10 ** digits;
  const r = Math.round(value * f) / f;
  return Object.is(r, -0) ? 0 : r;
}
