import type { Vec3 } from '../../../contracts/montage';
import { clipToObject, extentMm, rayThrough, type CameraState } from './camera';
import { lookup1d } from './cpu-reference';
import { clippedRange } from './ray-box';
import { stepMm, type RenderParams } from './render-params';
import { TABLE_SIZE } from './transfer-function';
import { trilinear, trilinearCorners, type CodeReader, type VolumeData } from './volume-data';

/** Composite opacity along a ray at which the ray is taken to have met a surface. */
export const PICK_OPACITY = 0.5;

/** Steps of the ray whose voxels are read at once (one box of codes, from wherever they are held). */
const CHUNK_STEPS = 32;

/** A volume as picking sees it: its geometry and where its codes are read. */
export type PickVolume = Pick<VolumeData, 'dims' | 'spacing' | 'axes' | 'codeMax'> & { reader: CodeReader };

/**
 * The first visible point along the ray through a pixel (NDC x, y in -1..1): where the
 * composite opacity, integrated with the transfer function's opacity-corrected table (`post`,
 * as the renderer classifies samples) inside the clip box, first passes `threshold`. Object space
 * (mm from the volume box's corner), or null when the ray misses or nothing there is opaque enough.
 * The codes are read a stretch of the ray at a time (the voxel box around CHUNK_STEPS steps), and
 * only until the surface is met.
 */
export function pickSurface(
  volume: PickVolume,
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
  const at = (t: number) => [0, 1, 2].map((a) => ray.origin[a]! + t * ray.direction[a]!) as Vec3;
  const corners = (p: Vec3) => trilinearCorners(volume.dims, p[0] / extent[0], p[1] / extent[1], p[2] / extent[2]);
  let opacity = 0;
  for (let t0 = range[0]; t0 <= range[1]; t0 += CHUNK_STEPS * step) {
    const t1 = Math.min(range[1], t0 + (CHUNK_STEPS - 1) * step);
    // Along a line each corner index moves one way, so the box of the stretch's ends holds every sample's.
    const [a, b] = [corners(at(t0)), corners(at(t1))];
    const from = [Math.min(a.x0, b.x0), Math.min(a.y0, b.y0), Math.min(a.z0, b.z0)];
    const to = [Math.max(a.x1, b.x1), Math.max(a.y1, b.y1), Math.max(a.z1, b.z1)];
    const codes = volume.reader.box(from, to);
    const [w, h] = [to[0]! - from[0]! + 1, to[1]! - from[1]! + 1];
    const code = (x: number, y: number, z: number) => codes[x - from[0]! + w * (y - from[1]! + h * (z - from[2]!))]!;
    for (let t = t0; t <= t1 + 1e-9; t += step) {
      const p = at(t);
      lookup1d(post, trilinear(corners(p), code) / volume.codeMax, TABLE_SIZE, sample);
      opacity += (1 - opacity) * sample[3]!;
      if (opacity >= threshold) return p;
    }
  }
  return null;
}

/** An object-space point (mm from the box corner) as fractional voxel indices. */
export function objectToVoxel(volume: Pick<VolumeData, 'spacing'>, p: Vec3): Vec3 {
  return p.map((v, a) => v / volume.spacing[a]! - 0.5) as Vec3;
}
