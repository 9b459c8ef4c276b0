import type { Vec3 } from './montage';

/**
 * The parts of a view that leave the renderer: the camera, the transfer function, the mode, the
 * lighting and the clip. They are data shared by the raycaster (which draws them), the view state
 * (which writes them into links and feedback entries) and the Worker (which validates entries).
 */

export type Projection = 'perspective' | 'orthographic';

/**
 * The camera as data. `orientation` rotates camera space (looking down -Z, up +Y) into world
 * (patient RAS, volume centred at the origin); `zoom` 1 fits the volume; `pan` moves the target
 * in units of the volume's bounding radius.
 */
export interface CameraState {
  orientation: [number, number, number, number];
  zoom: number;
  pan: [number, number];
  projection: Projection;
}

/**
 * A transfer function is data: control points in physical units (HU for CT), linear between
 * points, clamped beyond the ends. Opacity `a` is authored for a step of one voxel.
 */
export interface ControlPoint {
  value: number;
  r: number;
  g: number;
  b: number;
  a: number;
}

export type TransferFunction = ControlPoint[];

export type Mode = 'composite' | 'mip' | 'minip' | 'average';

export interface Lighting {
  enabled: boolean;
  ambient: number;
  diffuse: number;
  specular: number;
  shininess: number;
}

/** Clip box as fractions of the volume along each voxel axis, and one optional plane. */
export interface Clip {
  min: Vec3;
  max: Vec3;
  /** Keeps points p (texture space, 0..1 per axis) with dot(normal, p) <= distance. */
  plane: { normal: Vec3; distance: number } | null;
}

/** The reading workspace's views and layouts. */
export type ViewName = '3d' | 'axial' | 'coronal' | 'sagittal' | 'slices';
export type LayoutName = 'single' | '2x2' | '1+3';
export const VIEW_NAMES: readonly ViewName[] = ['3d', 'axial', 'coronal', 'sagittal', 'slices'];
export const LAYOUT_NAMES: readonly LayoutName[] = ['single', '2x2', '1+3'];
/** The 2D views: the three planes and the all-slices montage. */
export type SliceViewName = 'axial' | 'coronal' | 'sagittal' | 'slices';
export const SLICE_VIEW_NAMES: readonly SliceViewName[] = ['axial', 'coronal', 'sagittal', 'slices'];

/** The workspace part of a view (view-state version 2): layout, crosshair and each 2D view's window. */
export interface WorkspaceView {
  layout: LayoutName;
  /** The view shown alone (single) or large (1+3). */
  main: ViewName;
  /** A view double-clicked to fill the area, or null. */
  maximised: ViewName | null;
  /** The crosshair in patient RAS mm. */
  crosshair: Vec3;
  /** The physical values drawn black and white in each 2D view. */
  windows: Record<SliceViewName, [number, number]>;
  /** Nearest-voxel sampling in the slice views (else trilinear). */
  nearest: boolean;
  /** Each plane's thick slab (version 3); absent: one voxel thick, every plane. */
  thick?: Record<'axial' | 'coronal' | 'sagittal', ThickView>;
  /**
   * The slice planes' rotation about the crosshair (version 3), a unit quaternion (x, y, z, w)
   * turning the standard planes into the oblique ones; absent: the standard planes.
   */
  rotation?: [number, number, number, number];
  /** A prior of the same patient shown beside (version 3); absent: none. */
  prior?: PriorView;
}

/**
 * A prior beside today's study: which dataset, the plane its view shows, the offset (mm, RAS)
 * added to the crosshair to correct a shifted prior, and its own window (physical values).
 */
export interface PriorView {
  datasetId: string;
  /** The plane its view shows, or all three (2 × 2). */
  plane: 'axial' | 'coronal' | 'sagittal' | 'all';
  offset: [number, number, number];
  window: [number, number];
}

/** How a slice view thickens its plane: a slab of `mm` (0: one voxel) through which its samples combine. */
export interface ThickView {
  mm: number;
  mode: 'mip' | 'minip' | 'average';
}
