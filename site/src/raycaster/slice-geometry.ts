import { mat4, quat, vec3 } from 'gl-matrix';
import type { Vec3 } from '../../../contracts/montage';
import type { VolumeGeometry } from './camera';

/**
 * The slice views' geometry, pure: where each plane lies in patient space (RAS mm), which way it
 * faces on screen (radiological convention), and the maps between screen pixels, patient
 * millimetres, voxel indices and texture coordinates. Pixels are square in millimetres.
 */
export type SlicePlane = 'axial' | 'coronal' | 'sagittal';
export const SLICE_PLANES: readonly SlicePlane[] = ['axial', 'coronal', 'sagittal'];

/** A volume placed in patient space: voxel (i, j, k)'s centre is origin + Σ index · spacing · axis. */
export interface PatientGeometry extends VolumeGeometry {
  origin: Vec3;
}

/**
 * Screen directions in patient RAS. Axial: the patient's right on the screen's left, anterior up.
 * Coronal: right on the left, superior up. Sagittal: anterior on the left, superior up (as 3D
 * Slicer draws it). `normal` is the way Page Up and the wheel move the slice.
 */
export const PLANE_AXES: Record<SlicePlane, { right: Vec3; up: Vec3; normal: Vec3 }> = {
  axial: { right: [-1, 0, 0], up: [0, 1, 0], normal: [0, 0, 1] },
  coronal: { right: [-1, 0, 0], up: [0, 0, 1], normal: [0, 1, 0] },
  sagittal: { right: [0, -1, 0], up: [0, 0, 1], normal: [1, 0, 0] },
};

/** A plane's screen directions in patient RAS: `right` and `up` on the screen, `normal` the way Page Up moves it. */
export interface PlaneAxes {
  right: Vec3;
  up: Vec3;
  normal: Vec3;
}

/**
 * The slice planes' rotation about the crosshair (oblique and double-oblique reading), a unit
 * quaternion (x, y, z, w) turning the standard planes' normals into the rotated ones; the three
 * planes turn together, so they stay perpendicular. Plain float64 arrays: gl-matrix's functions
 * write into them without rounding to float32.
 */
export type PlaneRotation = [number, number, number, number];
export const STANDARD_PLANES: PlaneRotation = [0, 0, 0, 1];

/** Whether a rotation leaves the planes standard (within 1e-12). */
export function isStandard(rotation: PlaneRotation | undefined): boolean {
  return !rotation || (Math.abs(rotation[0]) < 1e-12 && Math.abs(rotation[1]) < 1e-12 && Math.abs(rotation[2]) < 1e-12);
}

const rotate = (rotation: PlaneRotation, v: Vec3): Vec3 => vec3.transformQuat([0, 0, 0], v, rotation) as Vec3;
const cross = (a: Vec3, b: Vec3): Vec3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (v: Vec3): Vec3 => {
  const n = Math.hypot(...v);
  return [v[0] / n, v[1] / n, v[2] / n];
};

/**
 * A plane's axes under a rotation. The normal turns with the rotation; `up` is the standard up
 * made perpendicular to it (so the view turning a plane about its own normal does not spin on the
 * screen: only the other planes' lines turn in it), or the turned up where the standard one lies
 * along the normal; `right` completes them with the standard plane's handedness. The standard
 * planes come back exactly (PLANE_AXES, bit for bit).
 */
export function planeAxes(plane: SlicePlane, rotation?: PlaneRotation): PlaneAxes {
  const standard = PLANE_AXES[plane];
  if (isStandard(rotation)) return standard;
  const normal = unit(rotate(rotation!, standard.normal));
  const along = dot(standard.up, normal);
  const flat: Vec3 = [standard.up[0] - along * normal[0], standard.up[1] - along * normal[1], standard.up[2] - along * normal[2]];
  const up = Math.hypot(...flat) > 1e-6 ? unit(flat) : unit(rotate(rotation!, standard.up));
  const handed = dot(standard.right, cross(standard.up, standard.normal));
  const c = cross(up, normal);
  return { right: [c[0] * handed, c[1] * handed, c[2] * handed], up, normal };
}

/** The rotation turned further by `radians` about a patient axis through the crosshair (right-handed). */
export function turnPlanes(rotation: PlaneRotation, axis: Vec3, radians: number): PlaneRotation {
  const turn = quat.setAxisAngle([0, 0, 0, 1], unit(axis), radians);
  const out = quat.multiply([0, 0, 0, 1], turn, rotation);
  return quat.normalize(out, out) as PlaneRotation;
}

/** The angle (radians, right-handed about `axis`) that turns direction `from` to `to`, both across the axis. */
export function angleAbout(axis: Vec3, from: Vec3, to: Vec3): number {
  return Math.atan2(dot(unit(axis), cross(from, to)), dot(from, to));
}

/**
 * Where the other two planes cross a slice view: for each, its line through the crosshair as a
 * screen direction (x right, y down, unit length). Standard planes give the view's horizontal
 * and vertical lines.
 */
export function crossLines(plane: SlicePlane, rotation?: PlaneRotation): Array<{ plane: SlicePlane; dx: number; dy: number }> {
  const own = planeAxes(plane, rotation);
  return SLICE_PLANES.filter((p) => p !== plane).map((other) => {
    const d = cross(planeAxes(other, rotation).normal, own.normal);
    const dx = dot(d, own.right);
    const dy = -dot(d, own.up);
    // The same way along each line as the planes turn (a handle on it never jumps to the other side).
    const n = Math.hypot(dx, dy) || 1;
    return { plane: other, dx: dx / n, dy: dy / n };
  });
}

/** A slice view's own zoom (1: the volume fits) and pan (mm along the screen's right and up). */
export interface SliceViewState {
  zoom: number;
  pan: [number, number];
}
export const FITTED: SliceViewState = { zoom: 1, pan: [0, 0] };

const dot = (a: readonly number[], b: readonly number[]) => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;
const add = (a: Vec3, b: Vec3, s = 1): Vec3 => [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s];

/** The patient letter a direction points to most (R/L, A/P, S/I). */
export function letterOf(direction: readonly number[]): string {
  const abs = direction.map(Math.abs);
  const axis = abs.indexOf(Math.max(...abs));
  const positive = direction[axis]! > 0;
  return ['RL', 'AP', 'SI'][axis]![positive ? 0 : 1]!;
}

/** The letters at a slice view's edges: the patient axis nearest each edge's direction. */
export function edgeLetters(plane: SlicePlane, rotation?: PlaneRotation): { left: string; right: string; top: string; bottom: string } {
  const { right, up } = planeAxes(plane, rotation);
  const neg = (v: Vec3): Vec3 => [-v[0], -v[1], -v[2]];
  return { left: letterOf(neg(right)), right: letterOf(right), top: letterOf(up), bottom: letterOf(neg(up)) };
}

/** Voxel indices (fractional; centres are whole) → patient mm. */
export function voxelToPatient(g: PatientGeometry, index: readonly number[]): Vec3 {
  let p: Vec3 = [...g.origin];
  for (let a = 0; a < 3; a++) p = add(p, g.axes[a]!, index[a]! * g.spacing[a]!);
  return p;
}

/**
 * The inverse of the matrix whose columns are the voxel axes scaled by their spacing (mm offset →
 * index), column-major, in float64: gl-matrix's float32 would move a voxel centre by 1e-6.
 */
function offsetToIndex(g: PatientGeometry): number[] {
  const [x, y, z] = g.axes;
  const s = g.spacing;
  const [a, b, c] = [x[0] * s[0], x[1] * s[0], x[2] * s[0]];
  const [d, e, f] = [y[0] * s[1], y[1] * s[1], y[2] * s[1]];
  const [h, i, j] = [z[0] * s[2], z[1] * s[2], z[2] * s[2]];
  // Columns (a b c), (d e f), (h i j); the inverse by cofactors.
  const det = a * (e * j - f * i) - d * (b * j - c * i) + h * (b * f - c * e);
  if (!(Math.abs(det) > 1e-12)) throw new Error('the volume axes are degenerate');
  return [
    (e * j - f * i) / det,
    (c * i - b * j) / det,
    (b * f - c * e) / det,
    (f * h - d * j) / det,
    (a * j - c * h) / det,
    (c * d - a * f) / det,
    (d * i - e * h) / det,
    (b * h - a * i) / det,
    (a * e - b * d) / det,
  ];
}

/** Patient mm → fractional voxel indices (the inverse of voxelToPatient). */
export function patientToVoxel(g: PatientGeometry, p: readonly number[]): Vec3 {
  const m = offsetToIndex(g);
  const d = [p[0]! - g.origin[0], p[1]! - g.origin[1], p[2]! - g.origin[2]];
  return [
    m[0]! * d[0]! + m[3]! * d[1]! + m[6]! * d[2]!,
    m[1]! * d[0]! + m[4]! * d[1]! + m[7]! * d[2]!,
    m[2]! * d[0]! + m[5]! * d[1]! + m[8]! * d[2]!,
  ];
}

/** The centre of the volume in patient mm. */
export function volumeCentre(g: PatientGeometry): Vec3 {
  return voxelToPatient(
    g,
    g.dims.map((n) => (n - 1) / 2),
  );
}

/** The 8 outer corners of the voxel box (half a voxel beyond the centres) in patient mm. */
function corners(g: PatientGeometry): Vec3[] {
  const out: Vec3[] = [];
  for (let c = 0; c < 8; c++)
    out.push(
      voxelToPatient(
        g,
        [0, 1, 2].map((a) => ((c >> a) & 1 ? g.dims[a]! - 0.5 : -0.5)),
      ),
    );
  return out;
}

/** The voxel axis most aligned with a plane's normal: its index, and the step (mm) one voxel moves. */
export function normalAxis(g: PatientGeometry, plane: SlicePlane, rotation?: PlaneRotation): { axis: number; stepMm: number } {
  return axisAlong(g, planeAxes(plane, rotation).normal);
}

/** The voxel axis most aligned with a direction: its index, and the step (mm) one voxel along it moves. */
export function axisAlong(g: PatientGeometry, n: Vec3): { axis: number; stepMm: number } {
  const align = g.axes.map((a) => Math.abs(dot(a, n)));
  const axis = align.indexOf(Math.max(...align));
  return { axis, stepMm: g.spacing[axis]! };
}

/** A slice view's position as a voxel index along its normal axis (rounded) out of the count. */
export function sliceIndex(
  g: PatientGeometry,
  plane: SlicePlane,
  crosshair: Vec3,
  rotation?: PlaneRotation,
): { index: number; count: number } {
  const { axis } = normalAxis(g, plane, rotation);
  const v = patientToVoxel(g, crosshair)[axis]!;
  return { index: Math.round(v), count: g.dims[axis]! };
}

/** Everything a slice view is drawn from: the plane through the crosshair, fitted to the view. */
export interface SliceFrame {
  plane: SlicePlane;
  /** The plane's screen directions (rotated for an oblique plane). */
  axes: PlaneAxes;
  /** Patient mm at the view's centre (on the slice plane). */
  centre: Vec3;
  /** Millimetres per pixel, the same both ways. */
  mmPerPixel: number;
  width: number;
  height: number;
}

/** The frame of a slice view `width`×`height` pixels through the crosshair. */
export function sliceFrame(
  g: PatientGeometry,
  plane: SlicePlane,
  crosshair: Vec3,
  view: SliceViewState,
  width: number,
  height: number,
  rotation?: PlaneRotation,
): SliceFrame {
  const axes = planeAxes(plane, rotation);
  const { right, up, normal } = axes;
  const box = corners(g);
  const span = (d: Vec3) => {
    const values = box.map((c) => dot(c, d));
    return { lo: Math.min(...values), hi: Math.max(...values) };
  };
  const r = span(right);
  const u = span(up);
  const mmPerPixel = Math.max((r.hi - r.lo) / width, (u.hi - u.lo) / height) / view.zoom;
  let centre: Vec3 = [0, 0, 0];
  centre = add(centre, right, (r.lo + r.hi) / 2 + view.pan[0]);
  centre = add(centre, up, (u.lo + u.hi) / 2 + view.pan[1]);
  centre = add(centre, normal, dot(crosshair, normal));
  return { plane, axes, centre, mmPerPixel, width, height };
}

/** A pixel of the view (x right, y down from its top-left corner; fractional) → patient mm. */
export function screenToPatient(f: SliceFrame, x: number, y: number): Vec3 {
  const { right, up } = f.axes;
  return add(add(f.centre, right, (x - f.width / 2) * f.mmPerPixel), up, (f.height / 2 - y) * f.mmPerPixel);
}

/** Patient mm → the view's pixel (x right, y down) and the distance from the slice plane (mm). */
export function patientToScreen(f: SliceFrame, p: readonly number[]): { x: number; y: number; depth: number } {
  const { right, up, normal } = f.axes;
  const d = [p[0]! - f.centre[0], p[1]! - f.centre[1], p[2]! - f.centre[2]];
  return { x: f.width / 2 + dot(d, right) / f.mmPerPixel, y: f.height / 2 - dot(d, up) / f.mmPerPixel, depth: dot(d, normal) };
}

/**
 * The view's clip space (x, y in -1..1, y up) → texture coordinates (0..1 over the voxel box, a
 * voxel centre at (i + 0.5) / n), as a column-major 4×4 matrix for the slice shader.
 */
export function clipToTexture(g: PatientGeometry, f: SliceFrame): mat4 {
  const { right, up } = f.axes;
  const halfW = (f.width / 2) * f.mmPerPixel;
  const halfH = (f.height / 2) * f.mmPerPixel;
  // clip → patient mm: p = centre + x · halfW · right + y · halfH · up
  const toPatient = mat4.fromValues(
    right[0] * halfW,
    right[1] * halfW,
    right[2] * halfW,
    0,
    up[0] * halfH,
    up[1] * halfH,
    up[2] * halfH,
    0,
    0,
    0,
    0,
    0,
    f.centre[0],
    f.centre[1],
    f.centre[2],
    1,
  );
  // patient mm → index: inverse(indexToOffset) · (p − origin); index → texture: (i + 0.5) / n
  const m = offsetToIndex(g);
  const toIndex = mat4.fromValues(m[0]!, m[1]!, m[2]!, 0, m[3]!, m[4]!, m[5]!, 0, m[6]!, m[7]!, m[8]!, 0, 0, 0, 0, 1);
  mat4.translate(toIndex, toIndex, [-g.origin[0], -g.origin[1], -g.origin[2]]);
  const toTexture = mat4.fromScaling(mat4.create(), [1 / g.dims[0], 1 / g.dims[1], 1 / g.dims[2]]);
  mat4.translate(toTexture, toTexture, [0.5, 0.5, 0.5]);
  return mat4.multiply(mat4.create(), mat4.multiply(mat4.create(), toTexture, toIndex), toPatient);
}

/** A scale bar: a round length (1, 2 or 5 × 10^n mm) near a fifth of the view's width, and its pixels. */
export function scaleBar(mmPerPixel: number, width: number): { mm: number; pixels: number } {
  const target = (width / 5) * mmPerPixel;
  const power = 10 ** Math.floor(Math.log10(target));
  const mm = [5, 2, 1].map((m) => m * power).find((m) => m <= target) ?? power;
  return { mm, pixels: mm / mmPerPixel };
}

/** The crosshair moved `voxels` along a plane's normal (one voxel of the axis most aligned with it). */
export function stepCrosshair(g: PatientGeometry, plane: SlicePlane, crosshair: Vec3, voxels: number, rotation?: PlaneRotation): Vec3 {
  return add(crosshair, planeAxes(plane, rotation).normal, voxels * normalAxis(g, plane, rotation).stepMm);
}

/**
 * The crosshair kept inside the voxel box (centres of the outermost voxels). A point already
 * inside comes back as it is, bit for bit (a shared link's crosshair must survive the round trip).
 */
export function clampToVolume(g: PatientGeometry, p: Vec3): Vec3 {
  const v = patientToVoxel(g, p);
  const clamped = v.map((x, a) => Math.min(g.dims[a]! - 1, Math.max(0, x)));
  return clamped.every((x, a) => x === v[a]) ? p : voxelToPatient(g, clamped);
}

/** The code of the voxel nearest a patient point, or null outside the volume. */
export function nearestVoxel(g: PatientGeometry, p: readonly number[]): Vec3 | null {
  const v = patientToVoxel(g, p).map(Math.round) as Vec3;
  return v.every((x, a) => x >= 0 && x < g.dims[a]!) ? v : null;
}

/** The geometry of a volume that carries no origin: centred on the patient origin. */
export function centredOrigin(g: VolumeGeometry): Vec3 {
  const half = g.dims.map((n) => (n - 1) / 2);
  const p = voxelToPatient({ ...g, origin: [0, 0, 0] }, half);
  return [-p[0], -p[1], -p[2]];
}

/**
 * Where a slice plane through the crosshair cuts the volume's box (the outer faces of the voxel
 * box): the polygon's corners in patient mm, in order around it; empty when it misses the box.
 */
export function planeOutline(g: PatientGeometry, plane: SlicePlane, crosshair: Vec3, rotation?: PlaneRotation): Vec3[] {
  const { right, up, normal: n } = planeAxes(plane, rotation);
  const level = dot(crosshair, n);
  const box = corners(g);
  const points: Vec3[] = [];
  // The box's 12 edges join corners that differ in one index bit.
  for (let a = 0; a < 8; a++) {
    for (const bit of [1, 2, 4]) {
      const b = a | bit;
      if (b === a) continue;
      const da = dot(box[a]!, n) - level;
      const db = dot(box[b]!, n) - level;
      if ((da < 0 && db < 0) || (da > 0 && db > 0) || da === db) continue;
      const t = da / (da - db);
      points.push([0, 1, 2].map((k) => box[a]![k]! + t * (box[b]![k]! - box[a]![k]!)) as Vec3);
    }
  }
  if (points.length < 3) return [];
  const centre = points.reduce<Vec3>((c, p) => add(c, p, 1 / points.length), [0, 0, 0]);
  const angle = (p: Vec3) => {
    const d: Vec3 = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
    return Math.atan2(dot(d, up), dot(d, right));
  };
  return points
    .sort((p, q) => angle(p) - angle(q))
    .filter((p, i, all) => i === 0 || Math.hypot(p[0] - all[i - 1]![0], p[1] - all[i - 1]![1], p[2] - all[i - 1]![2]) > 1e-9);
}
