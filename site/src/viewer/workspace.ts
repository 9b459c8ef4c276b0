import type { Vec3 } from '../../../contracts/montage';
import { SLICE_VIEW_NAMES as SLICE_VIEWS, type SliceViewName } from '../../../contracts/view-types';
import { fitOccupied } from '../raycaster/fit';
import { createInteractiveView, type InteractiveView, type InteractiveViewEvents } from '../raycaster/dom/interactive-view';
import { objectToVoxel, pickSurface } from '../raycaster/picking';
import type { LoadedVolume, Renderer } from '../raycaster/renderer';
import { clampToVolume, patientToScreen, STANDARD_PLANES, turnPlanes, volumeCentre, voxelToPatient } from '../raycaster/slice-geometry';
import type { Rect } from '../raycaster/slice-plan';
import { createPlaneOutlines, project3d } from './plane-outlines';
import type { PriorPane } from './prior-view';
import type { SliceTool } from './slice-input';
import { createSliceViews, type SliceLayers, type SliceSampling } from './slice-views';
import {
  DEFAULT_LAYOUT,
  deviceRect,
  layoutViews,
  toggleMaximised,
  type LayoutState,
  type ViewBox,
  type ViewName,
} from './workspace-layout';
import { unitWindows } from './workspace-readout';
import { createViewTiles, placeTiles } from './workspace-tiles';

/** What the workspace shows, beyond the 3D view's own state (with how its slice views sample: SliceSampling). */
export interface WorkspaceState extends SliceSampling {
  layout: LayoutState;
  /** The crosshair, in patient RAS mm. */
  crosshair: Vec3;
  /** Each 2D view's window: the physical values drawn black and white. */
  windows: Record<SliceViewName, [number, number]>;
}

/** The state a workspace starts in: the default layout, unit windows, trilinear one-voxel planes. */
function initialState(): WorkspaceState {
  const plane = () => ({ mm: 0, mode: 'mip' as const });
  return {
    layout: { ...DEFAULT_LAYOUT },
    crosshair: [0, 0, 0],
    windows: unitWindows(),
    nearest: false,
    thick: { axial: plane(), coronal: plane(), sagittal: plane() },
    rotation: [...STANDARD_PLANES],
  };
}

/** Takes a change into the state, keeping what it does not name (the crosshair is the workspace's to clamp). */
function mergeState(state: WorkspaceState, next: Partial<WorkspaceState>): void {
  if (next.layout) state.layout = { ...next.layout };
  if (next.windows) state.windows = { ...state.windows, ...next.windows };
  if (next.nearest !== undefined) state.nearest = next.nearest;
  if (next.thick) state.thick = { ...state.thick, ...next.thick };
  if (next.rotation) state.rotation = [...next.rotation];
}

export interface Workspace {
  readonly view: InteractiveView;
  /** After a volume was given to the 3D view: the slices follow it, the crosshair goes to its centre. */
  volumeChanged(initialWindow: [number, number]): void;
  readonly state: WorkspaceState;
  setState(next: Partial<WorkspaceState>): void;
  /** Frames what the transfer function leaves visible (the occupied bricks) at about 80 % of the 3D view's shorter side. */
  fit(): void;
  /** The 3D view's rectangle in the drawing buffer (null when not shown). */
  rectOf(view: ViewName): Rect | null;
  /** Redraws every view. */
  redraw(): void;
  /** Redraws the slice views (and the prior) at the next frame, telling no one: a zoom, a pan. */
  schedule(): void;
  /** Whether the slice planes are outlined in the 3D view. */
  showPlanes(on: boolean): void;
  /** Where a patient point is drawn in a view (CSS pixels from its top-left), or null when that view is not shown. */
  project(view: ViewName, p: Vec3): { x: number; y: number } | null;
  /** An SVG layer over a view for marks (made on first use; drawn by the caller, after `onDrawn`). */
  markLayer(view: ViewName): SVGSVGElement;
  /** The prior of the same patient shown beside, if any. */
  readonly prior: PriorSlot;
}

/**
 * A drawing tool that takes the left button in the slice views (and clicks in the 3D view) while
 * it is active, instead of moving the crosshair: `press` on button down, `drag` while it moves,
 * `release` on button up, each with the patient point under the pointer.
 */
export interface WorkspaceTool extends SliceTool {
  /** A click on the 3D view hit the rendered surface there. */
  surface(p: Vec3): void;
}

export interface WorkspaceOptions {
  area: HTMLElement;
  canvas: HTMLCanvasElement;
  /** Units and value mapping for the readout. */
  unit: () => string;
  /** 3D view events (frames, window/level on right-drag). */
  events: InteractiveViewEvents;
  /** After anything of the workspace's own state changed (crosshair, layout, windows). */
  onChange: () => void;
  /** After the views were drawn (slices, or the 3D view's frame): overlays that follow them redraw. */
  onDrawn?: () => void;
  /** The active drawing tool, if any (marks). */
  tool?: WorkspaceTool;
  /** What the slice views draw over the grey (a segmentation). */
  layers?: SliceLayers;
}

/**
 * The reading workspace: one WebGL canvas behind every view (so the slices sample the 3D view's
 * own texture), the views laid out over it as elements that take the pointer and keys, and a
 * crosshair in patient space that links the slice views.
 */
export function createWorkspace(options: WorkspaceOptions): Workspace {
  const { area, canvas } = options;
  const tiles = createViewTiles(area, (name) => setLayout(toggleMaximised(state.layout, name)));
  const view3d = tiles.elements.get('3d')!;
  const state = initialState();
  let boxes: ViewBox[] = [];
  const ratio = () => window.devicePixelRatio || 1;
  const boxOf = (name: ViewName) => boxes.find((b) => b.view === name) ?? null;
  const rectOf = (name: ViewName): Rect | null => {
    const b = boxOf(name);
    return b ? deviceRect(b, ratio(), canvas.height) : null;
  };
  const outlines = createPlaneOutlines(view3d);
  const prior = createPriorSlot(canvas, ratio, () => (place(), changed()));
  const drawPlanes = () => outlines.draw(volume(), boxOf('3d'), view.renderer.camera, state.crosshair, state.rotation);
  const changed = () => options.onChange();

  const view = createInteractiveView(
    canvas,
    {
      ...options.events,
      onFrame: (stats) => {
        // The prior's 3D view follows today's camera frame by frame (its slices did not move).
        prior.draw3d(stats.interactive);
        drawPlanes();
        options.onDrawn?.();
        options.events.onFrame?.(stats);
      },
      onClick: (x, y) => pick(x, y),
      onRestored: () => scheduleSlices(),
    },
    { input: view3d, rect: () => rectOf('3d'), sizesCanvas: false },
  );
  const volume = (): LoadedVolume | null => view.renderer.volume;

  const setCrosshair = (p: Vec3) => (volume() ? setState({ crosshair: p }) : undefined);
  const slices = createSliceViews(tiles.overlays, {
    renderer: () => view.renderer,
    crosshair: () => state.crosshair,
    setCrosshair,
    turnPlanes: (axis, radians) => setState({ rotation: turnPlanes(state.rotation, axis, radians) }),
    window: (name) => state.windows[name],
    setWindow: (name, window) => setState({ windows: { ...state.windows, [name]: window } }),
    sampling: () => state,
    boxOf,
    rectOf,
    unit: options.unit,
    schedule: () => scheduleSlices(),
    toggleMaximised: (name) => setLayout(toggleMaximised(state.layout, name)),
    tool: options.tool,
    layers: options.layers,
  });

  let slicesPending = 0;
  const drawSlices = () => {
    slicesPending = 0;
    const v = volume();
    if (!v || view.renderer.gl.isContextLost()) return;
    slices.draw(v);
    prior.draw();
    drawPlanes();
    options.onDrawn?.();
  };
  const scheduleSlices = () => {
    if (!slicesPending) slicesPending = requestAnimationFrame(drawSlices);
  };

  const pick = (x: number, y: number) => {
    const p = surfacePoint(view.renderer, boxOf('3d'), x, y);
    if (p && options.tool?.active()) options.tool.surface(p);
    else if (p) setCrosshair(p);
  };
  view3d.addEventListener('dblclick', () => {
    setLayout(toggleMaximised(state.layout, '3d'));
    fit();
  });

  const place = () => {
    const size = { width: area.clientWidth, height: area.clientHeight };
    boxes = layoutViews(state.layout, prior.split(size.width, size.height), size.height);
    area.dataset['layout'] = state.layout.maximised ? 'maximised' : state.layout.layout;
    placeTiles(tiles, boxes, canvas, size, ratio());
    // Whatever moved is drawn again; the drawing buffer keeps the rest.
    view.renderer.clear();
    view.schedule();
    scheduleSlices();
  };
  const setLayout = (layout: LayoutState) => {
    state.layout = layout;
    place();
    changed();
  };
  if (typeof ResizeObserver !== 'undefined') new ResizeObserver(place).observe(area);
  place();

  const setState = (next: Partial<WorkspaceState>) => {
    mergeState(state, next);
    if (next.crosshair) {
      const v = volume();
      state.crosshair = v ? clampToVolume(v, next.crosshair) : next.crosshair;
    }
    // Only a new layout moves views (and redraws the 3D one); windows, sampling and the crosshair are the 2D views' alone.
    if (next.layout) place();
    else scheduleSlices();
    changed();
  };

  const fit = () => {
    const b = boxOf('3d');
    const camera = b ? fitOccupied(view.renderer, b.width, b.height) : null;
    if (camera) view.setCamera(camera);
  };

  return {
    view,
    get state() {
      return state;
    },
    volumeChanged(initial) {
      const v = volume();
      if (!v) return;
      state.crosshair = volumeCentre(v);
      state.rotation = [...STANDARD_PLANES];
      for (const name of SLICE_VIEWS) state.windows[name] = [...initial];
      place();
    },
    setState,
    fit,
    rectOf,
    schedule: () => scheduleSlices(),
    redraw() {
      view.redraw();
      drawSlices();
    },
    showPlanes(on) {
      outlines.show(on);
      drawPlanes();
    },
    project(name, p) {
      const v = volume();
      const b = boxOf(name);
      if (!v || !b || name === 'slices') return null;
      if (name === '3d') return project3d(view.renderer.camera, v, b, p);
      return patientToScreen(slices.frameOf(name, b.width, b.height), p);
    },
    markLayer: tiles.markLayer,
    prior,
  };
}

/** Where a prior is shown beside today's study: the right half of the area while there is one. */
export interface PriorSlot {
  readonly pane: PriorPane | null;
  /** Shows this prior (the last one's textures freed), or none; the views are laid out again, and the change told. */
  set(pane: PriorPane | null): void;
  /** The width of the area left to today's views (all of it without a prior). */
  split(width: number, height: number): number;
  draw(): void;
  /** The prior's 3D view alone; `interactive`: today's 3D view is being turned. */
  draw3d(interactive: boolean): void;
}

function createPriorSlot(canvas: HTMLCanvasElement, ratio: () => number, place: () => void): PriorSlot {
  let pane: PriorPane | null = null;
  let box: ViewBox | null = null;
  const toDevice = (b: ViewBox) => deviceRect(b, ratio(), canvas.height);
  return {
    get pane() {
      return pane;
    },
    set(next) {
      if (pane !== next) pane?.dispose();
      pane = next;
      place();
    },
    split(width, height) {
      if (!pane) return width;
      // Two halves of one size (an odd pixel left between them), so the same layout gives the same boxes in each.
      const half = Math.floor(width / 2);
      box = { view: 'axial', x: width - half, y: 0, width: half, height };
      return half;
    },
    draw() {
      if (pane && box) pane.draw(box, toDevice);
    },
    draw3d(interactive) {
      pane?.draw3d(toDevice, interactive);
    },
  };
}

/** The patient point of the first visible surface along the ray through a CSS pixel of the 3D view, or null. */
function surfacePoint(r: Renderer, b: ViewBox | null, x: number, y: number): Vec3 | null {
  const v = r.volume;
  if (!v || !b) return null;
  const hit = pickSurface(
    { ...v, codeMax: v.sixteenBit ? 65535 : 255 },
    r.camera,
    r.params,
    r.tables().post,
    b.width / b.height,
    (x / b.width) * 2 - 1,
    1 - (y / b.height) * 2,
  );
  return hit ? voxelToPatient(v, objectToVoxel(v, hit)) : null;
}
