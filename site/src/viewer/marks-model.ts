import type { Mark, MarkKind } from '../../../contracts/api/marks';
import type { Vec3 } from '../../../contracts/montage';
import type { ValueDomain } from '../raycaster/transfer-function';
import type { CodeReader } from '../raycaster/volume-data';
import {
  isStandard,
  PLANE_AXES,
  planeAxes,
  patientToVoxel,
  voxelToPatient,
  type PatientGeometry,
  type PlaneRotation,
  type SlicePlane,
} from '../raycaster/slice-geometry';

/**
 * Marks, pure: lengths and areas in patient millimetres (RAS mm, so anisotropic voxels are already
 * accounted for), which marks a slice shows, and a region's statistics over the stored codes.
 */

type Shape = Pick<Mark, 'kind' | 'points' | 'plane'>;
const sub = (a: readonly number[], b: readonly number[]): Vec3 => [a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!];
const dot = (a: readonly number[], b: readonly number[]) => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;

/** A ruler's length in mm. */
export function rulerLength(a: Vec3, b: Vec3): number {
  return Math.hypot(...sub(b, a));
}

/** A point in a plane's own 2D frame (mm along its screen right and up). */
const inPlane = (plane: SlicePlane, p: readonly number[], o: readonly number[]) => {
  const d = sub(p, o);
  return { u: dot(d, PLANE_AXES[plane].right), v: dot(d, PLANE_AXES[plane].up) };
};

/** An ellipse's semi-axes (mm, along the plane's right and up) from its centre and a corner of its box. */
export function ellipseAxes(plane: SlicePlane, centre: Vec3, corner: Vec3): { a: number; b: number } {
  const { u, v } = inPlane(plane, corner, centre);
  return { a: Math.abs(u), b: Math.abs(v) };
}

/** A region's area in mm²: π·a·b for an ellipse, the shoelace formula for a polygon in its plane. */
export function regionArea(mark: Shape): number {
  if (!mark.plane) return 0;
  if (mark.kind === 'ellipse') {
    const { a, b } = ellipseAxes(mark.plane, mark.points[0]!, mark.points[1]!);
    return Math.PI * a * b;
  }
  if (mark.kind !== 'polygon') return 0;
  const o = mark.points[0]!;
  const q = mark.points.map((p) => inPlane(mark.plane!, p, o));
  let twice = 0;
  for (let i = 0; i < q.length; i++) {
    const a = q[i]!;
    const b = q[(i + 1) % q.length]!;
    twice += a.u * b.v - b.u * a.v;
  }
  return Math.abs(twice) / 2;
}

/** Whether a point (in the region's plane) lies inside the region: the ellipse equation, or ray crossing for a polygon. */
export function insideRegion(mark: Shape, p: readonly number[]): boolean {
  if (!mark.plane) return false;
  if (mark.kind === 'ellipse') {
    const { a, b } = ellipseAxes(mark.plane, mark.points[0]!, mark.points[1]!);
    if (a === 0 || b === 0) return false;
    const { u, v } = inPlane(mark.plane, p, mark.points[0]!);
    return (u / a) ** 2 + (v / b) ** 2 <= 1;
  }
  if (mark.kind !== 'polygon') return false;
  const o = mark.points[0]!;
  const q = mark.points.map((c) => inPlane(mark.plane!, c, o));
  const { u, v } = inPlane(mark.plane, p, o);
  let inside = false;
  for (let i = 0, j = q.length - 1; i < q.length; j = i++) {
    const a = q[i]!;
    const b = q[j]!;
    if (a.v > v !== b.v > v && u < ((b.u - a.u) * (v - a.v)) / (b.v - a.v) + a.u) inside = !inside;
  }
  return inside;
}

/** The thickness of a slice in a plane: the spacing of the voxel axis most along its normal. */
export function sliceThickness(g: Pick<PatientGeometry, 'axes' | 'spacing'>, plane: SlicePlane): number {
  const n = PLANE_AXES[plane].normal;
  const along = g.axes.map((axis) => Math.abs(dot(axis, n)));
  return g.spacing[along.indexOf(Math.max(...along))]!;
}

/** Signed distance (mm) of a point from the slice through `at` in a plane (rotated, for an oblique one). */
export const offSlice = (plane: SlicePlane, p: readonly number[], at: readonly number[], rotation?: PlaneRotation) =>
  dot(sub(p, at), planeAxes(plane, rotation).normal);

/**
 * Whether a slice view shows a mark: a point, or a region on this plane, within half a slice of
 * the slice through `at`; a ruler when the part between its ends crosses that slab. A region lies
 * on a standard plane, so an oblique view shows none.
 */
export function onSlice(mark: Shape, plane: SlicePlane, at: Vec3, thickness: number, rotation?: PlaneRotation): boolean {
  const half = thickness / 2 + 1e-6;
  const d = mark.points.map((p) => offSlice(plane, p, at, rotation));
  if (mark.kind === 'ruler') return Math.min(...d) <= half && Math.max(...d) >= -half;
  if (mark.kind === 'ellipse' || mark.kind === 'polygon') return mark.plane === plane && isStandard(rotation) && Math.abs(d[0]!) <= half;
  return Math.abs(d[0]!) <= half;
}

export interface RegionStats {
  /** Voxels whose centres lie inside the region, on its slice. */
  voxels: number;
  /** The region's area, mm² (geometric, not the voxel count). */
  area: number;
  mean: number;
  /** Sample standard deviation (n − 1); 0 for one voxel. */
  sd: number;
  min: number;
  max: number;
}

export interface StatsVolume extends PatientGeometry {
  reader: CodeReader;
  sixteenBit: boolean;
  domain: ValueDomain;
}

/**
 * A region's statistics in physical units over the stored codes: every voxel whose centre lies
 * within half a slice of the region's plane and inside the region. Only the voxel box around the
 * region is visited (read at once, from wherever the codes are held). Null when no voxel centre falls inside.
 */
export function regionStats(volume: StatsVolume, mark: Shape): RegionStats | null {
  if (!mark.plane || (mark.kind !== 'ellipse' && mark.kind !== 'polygon')) return null;
  const plane = mark.plane;
  const corners = regionBox(mark);
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (const c of corners) {
    const v = patientToVoxel(volume, c);
    for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k]!, v[k]!);
      hi[k] = Math.max(hi[k]!, v[k]!);
    }
  }
  const half = sliceThickness(volume, plane) / 2 + 1e-6;
  const from = lo.map((t) => Math.max(0, Math.floor(t - 1)));
  const to = hi.map((t, k) => Math.min(volume.dims[k]! - 1, Math.ceil(t + 1)));
  const codeMax = volume.sixteenBit ? 65535 : 255;
  const scale = (volume.domain.max - volume.domain.min) / codeMax;
  if (from.some((f, k) => f > to[k]!)) return null;
  const codes = volume.reader.box(from, to);
  const [bw, bh] = [to[0]! - from[0]! + 1, to[1]! - from[1]! + 1];
  let n = 0;
  let sum = 0;
  let sumSq = 0;
  let min = Infinity;
  let max = -Infinity;
  for (let k = from[2]!; k <= to[2]!; k++) {
    for (let j = from[1]!; j <= to[1]!; j++) {
      for (let i = from[0]!; i <= to[0]!; i++) {
        const p = voxelToPatient(volume, [i, j, k]);
        if (Math.abs(offSlice(plane, p, mark.points[0]!)) > half || !insideRegion(mark, p)) continue;
        const value = volume.domain.min + codes[i - from[0]! + bw * (j - from[1]! + bh * (k - from[2]!))]! * scale;
        n++;
        sum += value;
        sumSq += value * value;
        if (value < min) min = value;
        if (value > max) max = value;
      }
    }
  }
  if (n === 0) return null;
  const mean = sum / n;
  const variance = n > 1 ? Math.max(0, (sumSq - n * mean * mean) / (n - 1)) : 0;
  return { voxels: n, area: regionArea(mark), mean, sd: Math.sqrt(variance), min, max };
}

/** The corners (patient mm) of a region's box in its plane. */
function regionBox(mark: Shape): Vec3[] {
  const { right, up } = PLANE_AXES[mark.plane!];
  if (mark.kind === 'polygon') return mark.points.map((p) => [...p] as Vec3);
  const [c, corner] = [mark.points[0]!, mark.points[1]!];
  const { a, b } = ellipseAxes(mark.plane!, c, corner);
  return [-1, 1].flatMap((su) => [-1, 1].map((sv) => [0, 1, 2].map((k) => c[k]! + su * a * right[k]! + sv * b * up[k]!) as Vec3));
}

/** How a mark reads in a list: its kind and label, and its measure (length, area). */
export function describeMark(mark: Shape & Pick<Mark, 'label'>): string {
  const name: Record<MarkKind, string> = {
    point: 'Point',
    surface: 'Surface point',
    ruler: 'Ruler',
    ellipse: 'Ellipse',
    polygon: 'Polygon',
  };
  const measure =
    mark.kind === 'ruler'
      ? `${rulerLength(mark.points[0]!, mark.points[1]!).toFixed(1)} mm`
      : mark.kind === 'ellipse' || mark.kind === 'polygon'
        ? `${regionArea(mark).toFixed(1)} mm²`
        : '';
  return [name[mark.kind], mark.label ? `“${mark.label}”` : '', measure].filter(Boolean).join(' · ');
}
