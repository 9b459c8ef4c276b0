import { mat3, mat4, quat, vec3, vec4 } from 'gl-matrix';
import type { Vec3 } from '../../../contracts/montage';
import type { CameraState, Projection } from '../../../contracts/view-types';

/** The geometry the camera needs: voxel counts, spacing (mm) and the voxel axes in patient RAS. */
export interface VolumeGeometry {
  dims: Vec3;
  spacing: Vec3;
  axes: [Vec3, Vec3, Vec3];
}

export type { CameraState, Projection } from '../../../contracts/view-types';

export type StandardView = 'anterior' | 'posterior' | 'left' | 'right' | 'superior' | 'inferior';

export const FOV_Y = (30 * Math.PI) / 180;

/** Where the camera sits (from the target) and which way is up, in patient RAS. */
const VIEWS: Record<StandardView, { back: Vec3; up: Vec3 }> = {
  // Facing the patient: superior up, the patient's right on the screen's left.
  anterior: { back: [0, 1, 0], up: [0, 0, 1] },
  posterior: { back: [0, -1, 0], up: [0, 0, 1] },
  left: { back: [-1, 0, 0], up: [0, 0, 1] },
  right: { back: [1, 0, 0], up: [0, 0, 1] },
  // From above and from the feet, anterior up (the feet view is the radiological axial view).
  superior: { back: [0, 0, 1], up: [0, 1, 0] },
  inferior: { back: [0, 0, -1], up: [0, 1, 0] },
};

/** A camera looking at the volume from a standard patient direction, fitted, no pan. */
export function standardView(view: StandardView, projection: Projection = 'perspective'): CameraState {
  const { back, up } = VIEWS[view];
  const z = vec3.normalize(vec3.create(), back);
  const y = vec3.normalize(vec3.create(), up);
  const x = vec3.cross(vec3.create(), y, z);
  const basis = mat3.fromValues(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
  const q = quat.fromMat3(quat.create(), basis);
  quat.normalize(q, q);
  return { orientation: [q[0], q[1], q[2], q[3]], zoom: 1, pan: [0, 0], projection };
}

/** Volume extent in mm along its voxel axes. */
export function extentMm(geometry: VolumeGeometry): Vec3 {
  return geometry.dims.map((n, i) => n * geometry.spacing[i]!) as Vec3;
}

/** Object space (mm, box from 0 to the extent along the voxel axes) → world (patient RAS, centred). */
export function modelMatrix(geometry: VolumeGeometry): mat4 {
  const [ax, ay, az] = geometry.axes;
  const e = extentMm(geometry);
  const rotation = mat4.fromValues(ax[0], ax[1], ax[2], 0, ay[0], ay[1], ay[2], 0, az[0], az[1], az[2], 0, 0, 0, 0, 1);
  const centre = mat4.fromTranslation(mat4.create(), [-e[0] / 2, -e[1] / 2, -e[2] / 2]);
  return mat4.multiply(mat4.create(), rotation, centre);
}

/** Bounding-sphere radius of the volume in mm. */
export function radiusMm(geometry: VolumeGeometry): number {
  const e = extentMm(geometry);
  return Math.hypot(e[0], e[1], e[2]) / 2;
}

/** View and projection matrices for a canvas aspect ratio (width / height). */
export function cameraMatrices(state: CameraState, geometry: VolumeGeometry, aspect: number): { view: mat4; projection: mat4; eye: vec3 } {
  const r = radiusMm(geometry);
  const q = quat.fromValues(...state.orientation);
  const back = vec3.transformQuat(vec3.create(), [0, 0, 1], q);
  const up = vec3.transformQuat(vec3.create(), [0, 1, 0], q);
  const right = vec3.transformQuat(vec3.create(), [1, 0, 0], q);
  const target = vec3.create();
  vec3.scaleAndAdd(target, target, right, -state.pan[0] * r);
  vec3.scaleAndAdd(target, target, up, -state.pan[1] * r);
  // Fit the bounding sphere into the smaller side of the viewport.
  const fit = Math.min(1, aspect);
  const distance = r / Math.sin(FOV_Y / 2) / fit;
  const eye = vec3.scaleAndAdd(vec3.create(), target, back, distance / state.zoom);
  const view = mat4.lookAt(mat4.create(), eye, target, up);
  const projection = mat4.create();
  const near = Math.max(distance / state.zoom - 2 * r, 1e-3 * r);
  const far = distance / state.zoom + 2 * r;
  if (state.projection === 'perspective') {
    mat4.perspective(projection, FOV_Y, aspect, near, far);
  } else {
    const halfHeight = r / fit / state.zoom;
    mat4.ortho(projection, -halfHeight * aspect, halfHeight * aspect, -halfHeight, halfHeight, near, far);
  }
  return { view, projection, eye };
}

/** The matrix from clip space back to object space (mm): rays are built from it per pixel. */
export function clipToObject(state: CameraState, geometry: VolumeGeometry, aspect: number): mat4 {
  const { view, projection } = cameraMatrices(state, geometry, aspect);
  const mvp = mat4.multiply(mat4.create(), projection, mat4.multiply(mat4.create(), view, modelMatrix(geometry)));
  const inverse = mat4.invert(mat4.create(), mvp);
  if (!inverse) throw new Error('camera matrix is not invertible');
  return inverse;
}

/** The object-space ray through normalised device coordinates (x, y) ∈ [-1, 1]². */
export function rayThrough(inverse: mat4, x: number, y: number): { origin: vec3; direction: vec3 } {
  const near = vec3.transformMat4(vec3.create(), [x, y, -1], inverse);
  const far = vec3.transformMat4(vec3.create(), [x, y, 1], inverse);
  const direction = vec3.normalize(vec3.create(), vec3.subtract(vec3.create(), far, near));
  return { origin: near, direction };
}

/** Where a patient (world) point lands in normalised device coordinates. */
export function projectWorld(state: CameraState, geometry: VolumeGeometry, aspect: number, point: Vec3): [number, number] {
  const { view, projection } = cameraMatrices(state, geometry, aspect);
  const clip = vec3.transformMat4(vec3.create(), point, mat4.multiply(mat4.create(), projection, view));
  return [clip[0], clip[1]];
}

/** Orbits by screen-space angles (radians): yaw about the camera's up, pitch about its right. */
export function orbit(state: CameraState, yaw: number, pitch: number): CameraState {
  const q = quat.fromValues(...state.orientation);
  const turn = quat.create();
  quat.setAxisAngle(turn, [0, 1, 0], -yaw);
  quat.multiply(q, q, turn);
  quat.setAxisAngle(turn, [1, 0, 0], -pitch);
  quat.multiply(q, q, turn);
  quat.normalize(q, q);
  return { ...state, orientation: [q[0], q[1], q[2], q[3]] };
}

/** Zooms by a factor (> 1 closer), within sensible limits. */
export function zoomBy(state: CameraState, factor: number): CameraState {
  return { ...state, zoom: Math.min(20, Math.max(0.2, state.zoom * factor)) };
}

/** Pans by a fraction of the bounding radius along the screen axes. */
export function panBy(state: CameraState, dx: number, dy: number): CameraState {
  return { ...state, pan: [state.pan[0] + dx, state.pan[1] + dy] };
}

/**
 * The screen rectangle (NDC, x0 y0 x1 y1) that an object-space box can cover, grown by `margin`;
 * the whole screen when a corner is at or behind the eye (the projection is then unbounded).
 */
export function screenBounds(objectToClip: mat4, lo: Vec3, hi: Vec3, margin = 0): [number, number, number, number] {
  let x0 = Infinity;
  let y0 = Infinity;
  let x1 = -Infinity;
  let y1 = -Infinity;
  for (const p of clipCorners(objectToClip, lo, hi)) {
    if (p[3] <= 1e-6) return [-1, -1, 1, 1];
    x0 = Math.min(x0, p[0] / p[3]);
    x1 = Math.max(x1, p[0] / p[3]);
    y0 = Math.min(y0, p[1] / p[3]);
    y1 = Math.max(y1, p[1] / p[3]);
  }
  const clamp = (v: number) => Math.min(1, Math.max(-1, v));
  return [clamp(x0 - margin), clamp(y0 - margin), clamp(x1 + margin), clamp(y1 + margin)];
}

/**
 * Whether every point of an object-space box lies in front of the eye between the near and far
 * planes, so a rasterised surface inside it is never cut off by them.
 */
export function boxInDepthRange(objectToClip: mat4, lo: Vec3, hi: Vec3): boolean {
  return clipCorners(objectToClip, lo, hi).every((p) => p[3] > 1e-6 && p[2] > -p[3] && p[2] < p[3]);
}

/** The eight corners of an object-space box in clip space (homogeneous). */
function clipCorners(objectToClip: mat4, lo: Vec3, hi: Vec3): vec4[] {
  return Array.from({ length: 8 }, (_, i) =>
    vec4.transformMat4(vec4.create(), [i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2], 1], objectToClip),
  );
}

/** Share of the view's shorter side that a fitted box fills. */
export const FIT_FILL = 0.8;

/**
 * The camera turned as `state` is, panned to an object-space box (mm) and zoomed until its
 * picture's larger side fills `fill` of the view's shorter side (the occupied bricks, not the
 * whole volume with its air). Perspective is solved by a few rounds of measure and rescale.
 */
export function fitToBox(
  state: CameraState,
  geometry: VolumeGeometry,
  lo: Vec3,
  hi: Vec3,
  width: number,
  height: number,
  fill = FIT_FILL,
): CameraState {
  const aspect = width / height;
  const model = modelMatrix(geometry);
  const r = radiusMm(geometry);
  const corners = Array.from({ length: 8 }, (_, i) =>
    vec3.transformMat4(vec3.create(), [i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]], model),
  );
  const centre = vec3.transformMat4(vec3.create(), [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2], model);
  const q = quat.fromValues(...state.orientation);
  const right = vec3.transformQuat(vec3.create(), [1, 0, 0], q);
  const up = vec3.transformQuat(vec3.create(), [0, 1, 0], q);
  let next: CameraState = { ...state, pan: [-vec3.dot(centre, right) / r, -vec3.dot(centre, up) / r], zoom: 1 };
  for (let round = 0; round < 12; round++) {
    const { view, projection } = cameraMatrices(next, geometry, aspect);
    const toClip = mat4.multiply(mat4.create(), projection, view);
    let x0 = Infinity;
    let x1 = -Infinity;
    let y0 = Infinity;
    let y1 = -Infinity;
    for (const c of corners) {
      const p = vec4.transformMat4(vec4.create(), [c[0], c[1], c[2], 1], toClip);
      if (p[3] <= 1e-6) return next;
      x0 = Math.min(x0, p[0] / p[3]);
      x1 = Math.max(x1, p[0] / p[3]);
      y0 = Math.min(y0, p[1] / p[3]);
      y1 = Math.max(y1, p[1] / p[3]);
    }
    const size = Math.max(((x1 - x0) / 2) * width, ((y1 - y0) / 2) * height);
    if (!(size > 0)) return next;
    const factor = (fill * Math.min(width, height)) / size;
    // The picture's centre is moved to the view's: the target shifts by that many half-views at its depth.
    const cx = (x0 + x1) / 2;
    const cy = (y0 + y1) / 2;
    const fit = Math.min(1, aspect);
    const halfHeight =
      next.projection === 'perspective' ? Math.tan(FOV_Y / 2) * (r / Math.sin(FOV_Y / 2) / fit / next.zoom) : r / fit / next.zoom;
    const pan: [number, number] = [next.pan[0] - (cx * halfHeight * aspect) / r, next.pan[1] - (cy * halfHeight) / r];
    if (Math.abs(factor - 1) < 1e-4 && Math.abs(cx) < 1e-4 && Math.abs(cy) < 1e-4) break;
    next = { ...next, pan, zoom: Math.min(50, Math.max(0.05, next.zoom * factor)) };
  }
  return next;
}

/**
 * The same camera panned so that a world point (patient mm, the volume centred at the origin) lies
 * at the middle of the view: the orientation and zoom stay, only the target moves.
 */
export function centreOn(state: CameraState, geometry: VolumeGeometry, point: Vec3): CameraState {
  const r = radiusMm(geometry);
  const q = quat.fromValues(...state.orientation);
  const up = vec3.transformQuat(vec3.create(), [0, 1, 0], q);
  const right = vec3.transformQuat(vec3.create(), [1, 0, 0], q);
  return { ...state, pan: [-vec3.dot(right, point) / r, -vec3.dot(up, point) / r] };
}
