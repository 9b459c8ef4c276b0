/**
 * A segmentation's codes in one 3D texture whose every side is within the device's (or the volume
 * plan's) limit: where the study is deeper than the limit, its z range is cut into `fold` slabs laid
 * side by side along y (slice z at y offset ny·(z mod fold), layer z div fold). That texel order
 * is the codes' own order, so the codes upload as they are, with no copy; the shaders find a
 * voxel's texel as foldedTexel does (labels.glsl). Pure.
 */
import type { Vec3 } from '../../../contracts/montage';

export interface LabelFold {
  /** Slabs of z laid along y (1: the codes' own grid). */
  fold: number;
  /** The texture's size. */
  texture: Vec3;
}

/**
 * The fewest slabs that fit the codes of `dims` in a texture of sides at most `maxSide` and depth
 * at most `maxDepth` (the volume's slabs'); null when no fold does.
 */
export function labelFold(dims: Vec3, maxSide: number, maxDepth = maxSide): LabelFold | null {
  const [nx, ny, nz] = dims;
  if (nx > maxSide || ny > maxSide) return null;
  const fold = Math.ceil(nz / Math.min(maxSide, maxDepth));
  if (ny * fold > maxSide) return null;
  return { fold, texture: [nx, ny * fold, Math.ceil(nz / fold)] };
}

/** The texel of voxel v in a folded texture (what labels.glsl computes). */
export function foldedTexel(v: Vec3, dims: Vec3, fold: number): Vec3 {
  return [v[0], v[1] + dims[1] * (v[2] % fold), Math.floor(v[2] / fold)];
}
