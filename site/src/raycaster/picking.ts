import type { Vec3 } from '../../../contracts/montage';
import { clipToObject, extentMm, rayThrough, type CameraState } from './camera';
import { lookup1d } from './cpu-reference';
import { clippedRange } from './ray-box';
import { stepMm, type RenderParams } from './render-params';
import { TABLE_SIZE } from './transfer-function';
import { sampleTrilinear, type VolumeData } from './volume-data';

/** Composite opacity along a ray at which the ray is taken to have met a surface. */
export const PICK_OPACITY = 0.5;

/**
 * The first visible point along the ray through a pixel (NDC x, y in -1..1): where the
 * composite opacity, integrated with the transfer function's opacity-corrected table (`post`,
 * as the renderer classifies samples) inside the clip box, first passes `threshold`. Object space
 * (mm from the volume box's corner), or null when the ray misses or nothing there is opaque enough.
 */
export function pickSurface(
  volume: VolumeData,
  camera: CameraState,
  params: RenderParams,
  post: Float32Array,
  aspect: number,
  x: number,
  y: number,
  threshold = PICK_OPACITY,
): Vec3 | null {
  const extent = extentMm(volume);
  const ray = rayThrough(clipToObject(camera, volume, aspect), x, y);
  const range = clippedRange(ray.origin, ray.direction, extent, params.clip);
  if (!range) return null;
  const step = stepMm(params, volume.spacing);
  const sample = [0, 0, 0, 0];
  let opacity = 0;
  for (let t = range[0]; t <= range[1]; t += step) {
    const p = [0, 1, 2].map((a) => ray.origin[a]! + t * ray.direction[a]!) as Vec3;
    const s = sampleTrilinear(volume, p[0] / extent[0], p[1] / extent[1], p[2] / extent[2]);
    lookup1d(post, s, TABLE_SIZE, sample);
    opacity += (1 - opacity) * sample[3]!;
    if (opacity >= threshold) return p;
  }
  return null;
}

/** An object-space point (mm from the box corner) as fractional voxel indices. */
export function objectToVoxel(volume: Pick<VolumeData, 'spacing'>, p: Vec3): Vec3 {
  return p.map((v, a) => v / volume.spacing[a]! - 0.5) as Vec3;
}
