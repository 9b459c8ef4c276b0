import type { Clip } from './render-params';
import type { Vec3 } from '../../../contracts/montage';

type V = ArrayLike<number>;

/**
 * The parameter range [tNear, tFar] where the ray origin + t·direction (object space, mm) is
 * inside the volume box, within the clip box and on the kept side of the clip plane; null if empty.
 */
export function clippedRange(origin: V, direction: V, extent: Vec3, clip: Clip): [number, number] | null {
  let tNear = -Infinity;
  let tFar = Infinity;
  for (let a = 0; a < 3; a++) {
    const lo = clip.min[a]! * extent[a]!;
    const hi = clip.max[a]! * extent[a]!;
    const o = origin[a]!;
    const d = direction[a]!;
    if (Math.abs(d) < 1e-12) {
      if (o < lo || o > hi) return null;
      continue;
    }
    let t0 = (lo - o) / d;
    let t1 = (hi - o) / d;
    if (t0 > t1) [t0, t1] = [t1, t0];
    tNear = Math.max(tNear, t0);
    tFar = Math.min(tFar, t1);
  }
  if (clip.plane) {
    // The plane lives in texture space: n · (p / extent) <= distance.
    const n = clip.plane.normal.map((c, a) => c / extent[a]!);
    const nd = n[0]! * direction[0]! + n[1]! * direction[1]! + n[2]! * direction[2]!;
    const no = n[0]! * origin[0]! + n[1]! * origin[1]! + n[2]! * origin[2]! - clip.plane.distance;
    if (Math.abs(nd) < 1e-12) {
      if (no > 0) return null;
    } else {
      const t = -no / nd;
      if (nd > 0) tFar = Math.min(tFar, t);
      else tNear = Math.max(tNear, t);
    }
  }
  tNear = Math.max(tNear, 0);
  return tNear < tFar ? [tNear, tFar] : null;
}
