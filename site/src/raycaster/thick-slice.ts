import type { Vec3 } from '../../../contracts/montage';
import {
  axisAlong,
  PLANE_AXES,
  patientToVoxel,
  type PatientGeometry,
  type PlaneAxes,
  type SlicePlane,
  type SliceFrame,
} from './slice-geometry';

/** A plane as the thick slice needs it: its name, and its axes where it is rotated. */
type ThickPlane = { plane: SlicePlane; axes?: PlaneAxes };
const normalOf = (f: ThickPlane) => (f.axes ?? PLANE_AXES[f.plane]).normal;

/**
 * A thick slice of a slice view: the samples through `mm` millimetres centred on the plane,
 * combined by their maximum (MIP: vessels, nodules), minimum (MinIP: airways) or mean. Called a
 * thick slice here, apart from the renderer's texture slabs (how a large volume is split in memory).
 */
export type ThickMode = 'mip' | 'minip' | 'average';

export interface ThickSlice {
  /** The thickness in mm; 0 is the one-voxel plane. */
  mm: number;
  mode: ThickMode;
}

/** Samples each side of the plane at the most (a 513-sample slice), so a frame's cost stays bounded. */
export const MAX_THICK_HALF = 256;

/** The shader's THICK switch per mode (0: the one plane). */
export const THICK_DEFINE: Record<ThickMode, number> = { mip: 1, minip: 2, average: 3 };

/**
 * The samples of a thick slice: one a voxel along the volume axis nearest the plane's normal
 * (`stepMm`), `half` of them each side of the plane, so that they span at most `mm`; on the voxel
 * centres when the plane is on one, as the nearest-voxel plane is.
 */
export function thickSamples(g: PatientGeometry, frame: ThickPlane, mm: number): { stepMm: number; half: number } {
  const { stepMm } = axisAlong(g, normalOf(frame));
  const half = Number.isFinite(mm) && mm > 0 ? Math.min(MAX_THICK_HALF, Math.floor(mm / 2 / stepMm + 1e-9)) : 0;
  return { stepMm, half };
}

/** One sample step along the plane's normal, in texture coordinates (a voxel centre at (i + 0.5) / n). */
export function thickStepTexture(g: PatientGeometry, frame: SliceFrame, stepMm: number): Vec3 {
  const n = frame.axes.normal;
  const a = patientToVoxel(g, frame.centre);
  const b = patientToVoxel(
    g,
    frame.centre.map((c, i) => c + n[i]! * stepMm),
  );
  return [0, 1, 2].map((i) => (b[i]! - a[i]!) / g.dims[i]!) as Vec3;
}

/** The patient points of a thick slice's samples around a point of its plane (the CPU reference's). */
export function thickPoints(frame: ThickPlane, p: Vec3, stepMm: number, half: number): Vec3[] {
  const n = normalOf(frame);
  return Array.from({ length: 2 * half + 1 }, (_, k) => p.map((c, i) => c + n[i]! * stepMm * (k - half)) as Vec3);
}

/** The samples combined as the mode says (the samples inside the volume; none: null). */
export function combineThick(mode: ThickMode, values: readonly number[]): number | null {
  if (!values.length) return null;
  if (mode === 'mip') return Math.max(...values);
  if (mode === 'minip') return Math.min(...values);
  return values.reduce((a, b) => a + b, 0) / values.length;
}
