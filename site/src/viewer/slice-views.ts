/**
 * The workspace's slice views (the three planes and the all-slices montage) drawn from the shared
 * 3D texture, with their overlays, and their input bound to the workspace's state: each view's
 * zoom and pan live here, the crosshair, windows and layout in the workspace.
 */
import type { Vec3 } from '../../../contracts/montage';
import { SLICE_VIEW_NAMES, type SliceViewName } from '../../../contracts/view-types';
import type { LoadedVolume, Renderer } from '../raycaster/renderer';
import {
  FITTED,
  patientToScreen,
  screenToPatient,
  sliceFrame,
  stepCrosshair,
  type PlaneRotation,
  type SliceFrame,
  type SlicePlane,
  type SliceViewState,
} from '../raycaster/slice-geometry';
import { bindPlaneHandle } from './plane-handles';
import { montageGrid, montagePick, scaleGrid, type Rect, type SliceLabels } from '../raycaster/slice-plan';
import type { ThickSlice } from '../raycaster/thick-slice';
import { bindSliceInput, type SliceTool } from './slice-input';
import type { ViewBox, ViewName } from './workspace-layout';
import { pinchSliceView, valueReadout, zoomSliceView } from './workspace-readout';
import { drawMontageOverlay, drawPlaneOverlay, type SliceOverlay } from './workspace-tiles';

/** How the slice views sample the volume (part of the workspace's state). */
export interface SliceSampling {
  /** Nearest-voxel sampling in the slice views (else trilinear). */
  nearest: boolean;
  /** Each plane's thick slice (0 mm: the one-voxel plane). */
  thick: Record<SlicePlane, ThickSlice>;
  /** The planes' rotation about the crosshair (standard: unrotated). */
  rotation: PlaneRotation;
}

/** The workspace as the slice views see it. */
export interface SliceViewsHost {
  renderer(): Renderer;
  crosshair(): Vec3;
  setCrosshair(p: Vec3): void;
  /** Turns the three planes together about a patient axis through the crosshair. */
  turnPlanes(axis: Vec3, radians: number): void;
  window(name: SliceViewName): [number, number];
  setWindow(name: SliceViewName, window: [number, number]): void;
  /** How the slice views sample: the nearest voxel (else trilinear), and each plane's thick slice. */
  sampling(): SliceSampling;
  /** A view's box in CSS pixels and its rectangle in the drawing buffer, or null when not shown. */
  boxOf(name: ViewName): ViewBox | null;
  rectOf(name: ViewName): Rect | null;
  /** The study's unit for the value readout. */
  unit(): string;
  /** Asks for the slice views to be drawn at the next animation frame. */
  schedule(): void;
  toggleMaximised(name: SliceViewName): void;
  tool?: SliceTool | undefined;
  /** A segmentation over the grey, if one is shown. */
  layers?: SliceLayers | undefined;
}

/** What the slice views draw over the grey (a segmentation), and name at a point in the readout. */
export interface SliceLayers {
  draw(): SliceLabels | null;
  nameAt(p: Vec3): string;
}

export interface SliceViews {
  /** A plane's frame for a view of that size (CSS or device pixels, as given). */
  frameOf(plane: SlicePlane, width: number, height: number): SliceFrame;
  /** Draws every slice view shown, with its overlay. */
  draw(v: LoadedVolume): void;
}

export function createSliceViews(overlays: Map<SliceViewName, SliceOverlay>, host: SliceViewsHost): SliceViews {
  const zoomPan: Record<SliceViewName, SliceViewState> = {
    axial: { ...FITTED },
    coronal: { ...FITTED },
    sagittal: { ...FITTED },
    slices: { ...FITTED },
  };
  const volume = (): LoadedVolume | null => host.renderer().volume;
  const frameOf = (plane: SlicePlane, width: number, height: number) =>
    sliceFrame(volume()!, plane, host.crosshair(), zoomPan[plane], width, height, host.sampling().rotation);
  /** The montage as it is drawn (laid out in device pixels), in CSS pixels for the pointer and the outline. */
  const cssMontage = (v: LoadedVolume) => {
    const rect = host.rectOf('slices')!;
    return scaleGrid(montageGrid(v, rect.width, rect.height), host.boxOf('slices')!.width / rect.width);
  };
  const drawOverlay = (v: LoadedVolume, name: SliceViewName) => {
    const o = overlays.get(name)!;
    const { width, height } = host.boxOf(name)!;
    if (name === 'slices') drawMontageOverlay(o, v, cssMontage(v), host.crosshair());
    else drawPlaneOverlay(o, v, frameOf(name, width, height), host.crosshair(), host.sampling().thick[name], host.sampling().rotation);
  };
  /** A plane view's axes and the crosshair's place in it, in CSS pixels (null without a volume or the view). */
  const placeIn = (plane: SlicePlane) => {
    const box = host.boxOf(plane);
    if (!volume() || !box) return null;
    const frame = frameOf(plane, box.width, box.height);
    return { axes: frame.axes, cross: patientToScreen(frame, host.crosshair()) };
  };

  for (const name of SLICE_VIEW_NAMES) {
    const o = overlays.get(name)!;
    const plane = name === 'slices' ? null : name;
    bindSliceInput(name, o.element, {
      pointAt: (x, y) => {
        const v = volume();
        if (!v) return null;
        if (!plane) return montagePick(v, cssMontage(v), x, y)?.patient ?? null;
        const { width, height } = host.boxOf(plane)!;
        return screenToPatient(frameOf(plane, width, height), x, y);
      },
      showValue: (p) => {
        const v = volume();
        const segment = v && p ? host.layers?.nameAt(p) : '';
        o.value.textContent = v && p ? `${valueReadout(v, p, host.unit())}${segment ? ` · ${segment}` : ''}` : '';
      },
      setCrosshair: host.setCrosshair,
      window: () => host.window(name),
      setWindow: (w) => host.setWindow(name, w),
      range: () => {
        const v = volume();
        return v ? v.domain.max - v.domain.min : null;
      },
      step: (voxels) => {
        const v = volume();
        if (v && plane) host.setCrosshair(stepCrosshair(v, plane, host.crosshair(), voxels, host.sampling().rotation));
      },
      zoom: (factor) => {
        zoomPan[name] = zoomSliceView(zoomPan[name], factor);
        host.schedule();
      },
      pinch: (factor, mid, dx, dy) => {
        const box = plane && volume() ? host.boxOf(plane) : null;
        if (!plane || !box) return;
        const frameAt = (view: SliceViewState) =>
          sliceFrame(volume()!, plane, host.crosshair(), view, box.width, box.height, host.sampling().rotation);
        zoomPan[plane] = pinchSliceView(frameAt, zoomPan[plane], factor, mid, dx, dy);
        host.schedule();
      },
      resetView: () => {
        zoomPan[name] = { ...FITTED };
        host.schedule();
      },
      toggleMaximised: () => host.toggleMaximised(name),
      tool: host.tool,
    });
    for (const { handle } of o.lines)
      bindPlaneHandle(handle, o.element, { place: () => (plane ? placeIn(plane) : null), turn: host.turnPlanes });
  }

  return {
    frameOf,
    draw(v) {
      const renderer = host.renderer();
      for (const name of SLICE_VIEW_NAMES) {
        const rect = host.rectOf(name);
        if (!rect) continue;
        const window = host.window(name);
        const { nearest, thick } = host.sampling();
        const labels = host.layers?.draw() ?? undefined;
        const common = { window, nearest, ...(labels ? { labels } : {}) };
        if (name === 'slices') renderer.renderSlice({ montage: montageGrid(v, rect.width, rect.height), ...common }, rect);
        else renderer.renderSlice({ frame: frameOf(name, rect.width, rect.height), thick: thick[name], ...common }, rect);
        drawOverlay(v, name);
      }
    },
  };
}
