/**
 * What the workspace's slice views say and how their keys and zoom step, as pure functions: the
 * value under the pointer, each plane's position readout, the montage's tile readout, the help
 * texts, the key-step table and the zoom limits. The DOM modules only put these on the page.
 */
import type { Vec3 } from '../../../contracts/montage';
import { thickSamples, type ThickMode, type ThickSlice } from '../raycaster/thick-slice';
import type { SliceViewName } from '../../../contracts/view-types';
import {
  FITTED,
  letterOf,
  isStandard,
  nearestVoxel,
  patientToScreen,
  PLANE_AXES,
  planeAxes,
  screenToPatient,
  sliceIndex,
  type PlaneRotation,
  type SliceFrame,
  type PatientGeometry,
  type SlicePlane,
  type SliceViewState,
} from '../raycaster/slice-geometry';
import type { ValueDomain } from '../raycaster/transfer-function';
import type { CodeReader } from '../raycaster/volume-data';
import { VIEW_LABELS } from './workspace-layout';

/** A volume as the readouts see it: its geometry, where its stored codes are read, and their physical range. */
export interface ReadoutVolume extends PatientGeometry {
  sixteenBit: boolean;
  domain: ValueDomain;
  reader: CodeReader;
}

/** The stored value at the voxel nearest a patient point, in the study's unit (and the 16-bit code), or '' outside the volume. */
export function valueReadout(v: ReadoutVolume, p: Vec3, unit: string): string {
  const voxel = nearestVoxel(v, p);
  if (!voxel) return '';
  const code = v.reader.box(voxel, voxel)[0]!;
  const codeMax = v.sixteenBit ? 65535 : 255;
  const value = v.domain.min + (code / codeMax) * (v.domain.max - v.domain.min);
  const shown = Number.isInteger(value) ? String(value) : value.toFixed(Math.abs(value) >= 100 ? 1 : 3);
  return `${shown}${unit ? ` ${unit}` : ''}${v.sixteenBit ? ` (stored ${code})` : ''} at voxel ${voxel.join(', ')}`;
}

/**
 * A plane's readout: the patient letter and distance of the crosshair along its normal, and its
 * slice index (of the voxel axis nearest the normal, and that the plane is oblique where rotated).
 */
export function planeReadout(
  v: PatientGeometry,
  plane: SlicePlane,
  crosshair: Vec3,
  rotation?: PlaneRotation,
): { text: string; mm: number; index: number } {
  const n = planeAxes(plane, rotation).normal;
  const along = crosshair[0] * n[0] + crosshair[1] * n[1] + crosshair[2] * n[2];
  const letter = letterOf(along >= 0 ? n : [-n[0], -n[1], -n[2]]);
  const { index, count } = sliceIndex(v, plane, crosshair, rotation);
  // Oblique when the plane's own normal turned (turning the others about it leaves it standard).
  const standard = PLANE_AXES[plane].normal;
  const oblique = isStandard(rotation) || n.every((c, k) => Math.abs(c - standard[k]!) < 1e-9) ? '' : ' · oblique';
  return { text: `${letter} ${Math.abs(along).toFixed(1)} mm · slice ${index} of 0–${count - 1}${oblique}`, mm: along, index };
}

/** The montage's readout: which stored slice the crosshair is on. */
export function montageReadout(slice: number, count: number): string {
  return `Slice ${slice} of 0–${count - 1}`;
}

/** The 3D view's accessible description of its input. */
export const HELP_3D =
  '3D view: drag to rotate, shift-drag to pan, wheel or plus and minus to zoom, arrow keys to rotate, click to move the crosshair to the surface, double-click to maximise and fit';

/** A slice view's (or the montage's) accessible description of its input. */
export function sliceHelp(name: SliceViewName): string {
  return name === 'slices'
    ? 'All slices: every stored slice tiled; click a tile to move the crosshair to that slice; right-drag for window; double-click to maximise'
    : `${VIEW_LABELS[name]} slice: click or drag to move the crosshair, wheel, arrow keys or Page Up and Page Down to change slice, control-wheel to zoom, right-drag for window, double-click to maximise`;
}

/** Voxels along the view's normal that each key steps the crosshair. */
export const SLICE_KEY_STEPS: Readonly<Record<string, number>> = {
  ArrowUp: 1,
  ArrowRight: 1,
  ArrowDown: -1,
  ArrowLeft: -1,
  PageUp: 10,
  PageDown: -10,
};

/** Voxels a wheel notch steps: one, ten with Shift; away from the reader (deltaY < 0) is forward. */
export function wheelStep(deltaY: number, shift: boolean): number {
  return (deltaY < 0 ? 1 : -1) * (shift ? 10 : 1);
}

/** The slice views' zoom range, relative to the fitted view. */
export const ZOOM_LIMITS = { min: 0.25, max: 40 } as const;

/** A slice view zoomed by a factor, kept within the limits (its pan unchanged). */
export function zoomSliceView(view: SliceViewState, factor: number): SliceViewState {
  return { ...view, zoom: Math.min(ZOOM_LIMITS.max, Math.max(ZOOM_LIMITS.min, view.zoom * factor)) };
}

/**
 * A slice view pinched: zoomed by `factor` about the fingers' midpoint `mid`, which moved by
 * (dx, dy) pixels since, so that the patient point that was under the fingers stays under them.
 * `frameAt` is the view's frame for a zoom and pan (pixels as `mid` is given).
 */
export function pinchSliceView(
  frameAt: (view: SliceViewState) => SliceFrame,
  view: SliceViewState,
  factor: number,
  mid: { x: number; y: number },
  dx: number,
  dy: number,
): SliceViewState {
  const held = screenToPatient(frameAt(view), mid.x - dx, mid.y - dy);
  const zoomed = zoomSliceView(view, factor);
  const after = frameAt(zoomed);
  const at = patientToScreen(after, held);
  // The pan moves the view's centre along its right and up, in mm: the held point lands back under the fingers.
  return { zoom: zoomed.zoom, pan: [zoomed.pan[0] + (at.x - mid.x) * after.mmPerPixel, zoomed.pan[1] + (mid.y - at.y) * after.mmPerPixel] };
}

/** What a key does to a slice view: a step along its normal, a zoom factor, the fitted view, or nothing. */
export type SliceKeyAction = { step: number } | { zoom: number } | { reset: SliceViewState } | null;

/** The action of a key in a slice view (arrows and Page Up/Down step, plus and minus zoom, Home fits). */
export function sliceKeyAction(key: string): SliceKeyAction {
  if (key in SLICE_KEY_STEPS) return { step: SLICE_KEY_STEPS[key]! };
  if (key === '+' || key === '=') return { zoom: 1.25 };
  if (key === '-') return { zoom: 0.8 };
  if (key === 'Home') return { reset: { ...FITTED } };
  return null;
}

/** Every slice view's window at [0, 1] (until a volume gives them its own). */
export function unitWindows(): Record<SliceViewName, [number, number]> {
  return { axial: [0, 1], coronal: [0, 1], sagittal: [0, 1], slices: [0, 1] };
}

const THICK_NAMES: Record<ThickMode, string> = { mip: 'MIP', minip: 'MinIP', average: 'Mean' };

/**
 * A thick slice's readout: its mode and the thickness its samples cover (a voxel each, so what is
 * asked for rounded down to whole slices), and that marks and statistics stay on the central
 * plane; '' for the one-voxel plane.
 */
export function thickReadout(v: PatientGeometry, plane: SlicePlane, thick: ThickSlice | undefined, rotation?: PlaneRotation): string {
  if (!thick) return '';
  const { stepMm, half } = thickSamples(v, { plane, axes: planeAxes(plane, rotation) }, thick.mm);
  if (!half) return '';
  const slices = 2 * half + 1;
  return `${THICK_NAMES[thick.mode]} ${(slices * stepMm).toFixed(1)} mm (${slices} slices); marks and statistics on the central plane`;
}
