/**
 * The prior beside today's study: one slice view of the prior (its own renderer on the shared
 * canvas, its own window and zoom) that follows today's crosshair in patient coordinates, shifted
 * by the offset, with the readout, letters and scale of a slice view. A click moves today's
 * crosshair; the wheel scrolls both (linked) or the prior alone. No marks are drawn on it: marks
 * and feedback stay with their own dataset.
 */
import type { Vec3 } from '../../../contracts/montage';
import type { LoadedVolume, Renderer } from '../raycaster/renderer';
import {
  axisAlong,
  FITTED,
  planeAxes,
  screenToPatient,
  SLICE_PLANES,
  sliceFrame,
  type PlaneRotation,
  type SlicePlane,
  type SliceFrame,
  type SliceViewState,
} from '../raycaster/slice-geometry';
import type { Rect } from '../raycaster/slice-plan';
import type { CameraState } from '../raycaster/camera';
import type { RenderParams } from '../raycaster/render-params';
import type { TransferFunction } from '../raycaster/transfer-function';
import { priorPoint, relinkedOffset, todayPoint, type PriorState } from './prior-model';
import { bindSliceInput } from './slice-input';
import { layoutViews, type ViewBox } from './workspace-layout';
import { pinchSliceView, valueReadout, zoomSliceView } from './workspace-readout';
import { drawPlaneOverlay, PLANE_COLOURS, sliceOverlay, type SliceOverlay } from './workspace-tiles';

/** What the prior asks of the workspace. */
export interface PriorHost {
  crosshair(): Vec3;
  setCrosshair(p: Vec3): void;
  rotation(): PlaneRotation;
  nearest(): boolean;
  /** Today's 3D view: its camera, rendering parameters and transfer function (what the prior's 3D view follows). */
  camera(): CameraState;
  params(): RenderParams;
  transferFunction(): TransferFunction;
  unit(): string;
  /** Redraw the slice views at the next frame. */
  schedule(): void;
  /** The prior's state changed (for the address). */
  changed(): void;
}

export interface PriorPane {
  readonly renderer: Renderer;
  readonly state: PriorState;
  /** Whether the wheel scrolls today's study and the prior together. */
  readonly linked: boolean;
  set(next: Partial<PriorState>): void;
  setLinked(on: boolean): void;
  /** The point a plane's view of the prior shows now (its frame, RAS mm). */
  point(plane: SlicePlane): Vec3;
  /**
   * Draws it in its box of the area (CSS pixels); `toDevice` gives a box's rectangle of the
   * drawing buffer; `interactive`: today's 3D view is being turned (the prior's at half resolution).
   */
  draw(box: ViewBox, toDevice: (b: ViewBox) => Rect, interactive?: boolean): void;
  /** Its 3D view alone, where it has one (today's camera moved; its slices did not). */
  draw3d(toDevice: (b: ViewBox) => Rect, interactive: boolean): void;
  /** The prior's 3D view's own transfer function (a preset), or null: the same as today's. */
  setTransferFunction(tf: TransferFunction | null): void;
  /** Its tiles leave the page and its renderer frees its textures. */
  dispose(): void;
}

/** The planes a prior's views show: one, or all three (2 × 2: axial, coronal, then sagittal). */
const planesOf = (plane: PriorState['plane']): SlicePlane[] => (plane === 'all' ? [...SLICE_PLANES] : [plane]);

/** One plane's view of the prior: its tile, overlay, zoom and pan, and its box now. */
interface PriorTile {
  plane: SlicePlane;
  element: HTMLElement;
  overlay: SliceOverlay;
  zoomPan: SliceViewState;
  box: ViewBox | null;
}

export function createPriorPane(area: HTMLElement, renderer: Renderer, name: string, initial: PriorState, host: PriorHost): PriorPane {
  let state: PriorState = { ...initial, offset: [...initial.offset], window: [...initial.window] };
  /** With scrolling unlinked: each plane's place along its normal (mm). */
  let held: Partial<Record<SlicePlane, number>> | null = null;
  let tiles: PriorTile[] = [];
  /** With all three planes, the prior's 3D view in the 3D view's place, following today's camera. */
  let view3d: Prior3d | null = null;
  let ownTf: TransferFunction | null = null;
  /** Where the 3D view was last placed (CSS pixels of the area). */
  let at3d: ViewBox | null = null;
  const volume = (): LoadedVolume | null => renderer.volume;
  const normal = (plane: SlicePlane) => planeAxes(plane, host.rotation()).normal;
  const point = (plane: SlicePlane) => priorPoint(host.crosshair(), state.offset, normal(plane), held?.[plane] ?? null);
  const frameAt = (t: PriorTile, view: SliceViewState, width = t.box!.width, height = t.box!.height): SliceFrame =>
    sliceFrame(volume()!, t.plane, point(t.plane), view, width, height, host.rotation());
  const moved = () => {
    host.schedule();
    host.changed();
  };

  /** A plane's tile (its lines are the other planes', without handles: the planes are turned in today's views). */
  const makeTile = (plane: SlicePlane): PriorTile => {
    const element = priorTile(
      `prior-${plane}-view`,
      `Prior study, ${name}, ${plane} slice: click or drag to move the crosshair, wheel or arrow keys to scroll, control-wheel to zoom, right-drag for its window`,
      `Prior · ${name}`,
      PLANE_COLOURS[plane],
    );
    const t: PriorTile = { plane, element, overlay: sliceOverlay(plane, element), zoomPan: { ...FITTED }, box: null };
    for (const line of t.overlay.lines) line.handle.remove();
    bindInput(t);
    area.append(t.element);
    return t;
  };
  const makeTiles = () => {
    for (const t of tiles) t.element.remove();
    view3d?.element.remove();
    tiles = planesOf(state.plane).map(makeTile);
    view3d = tiles.length > 1 ? createPrior3d(renderer, name, host, () => ownTf) : null;
    if (view3d) area.append(view3d.element);
  };
  const bindInput = (t: PriorTile) =>
    bindSliceInput(t.plane, t.element, {
      pointAt: (x, y) => (volume() && t.box ? screenToPatient(frameAt(t, t.zoomPan), x, y) : null),
      showValue: (p) => {
        const v = volume();
        t.overlay.value.textContent = v && p ? valueReadout(v, p, host.unit()) : '';
      },
      setCrosshair: (p) => host.setCrosshair(todayPoint(p, state.offset, host.crosshair(), normal(t.plane), held === null)),
      window: () => state.window,
      setWindow: (w) => pane.set({ window: w }),
      range: () => {
        const v = volume();
        return v ? v.domain.max - v.domain.min : null;
      },
      step: (voxels) => {
        const v = volume();
        if (!v) return;
        const n = normal(t.plane);
        const along = voxels * axisAlong(v, n).stepMm;
        const p = host.crosshair();
        if (!held) return host.setCrosshair([p[0] + n[0] * along, p[1] + n[1] * along, p[2] + n[2] * along]);
        held[t.plane] = (held[t.plane] ?? 0) + along;
        moved();
      },
      zoom: (factor) => {
        t.zoomPan = zoomSliceView(t.zoomPan, factor);
        host.schedule();
      },
      pinch: (factor, mid, dx, dy) => {
        if (!volume() || !t.box) return;
        t.zoomPan = pinchSliceView((view) => frameAt(t, view), t.zoomPan, factor, mid, dx, dy);
        host.schedule();
      },
      resetView: () => {
        t.zoomPan = { ...FITTED };
        host.schedule();
      },
      toggleMaximised: () => undefined,
    });
  makeTiles();

  const pane: PriorPane = {
    renderer,
    get state() {
      return state;
    },
    get linked() {
      return held === null;
    },
    set(next) {
      const planes = next.plane && next.plane !== state.plane;
      state = { ...state, ...next };
      if (planes) [held, state.offset] = [null, held ? relinked() : state.offset];
      if (planes) makeTiles();
      moved();
    },
    setLinked(on) {
      if (on === (held === null)) return;
      if (on) [state, held] = [{ ...state, offset: relinked() }, null];
      else held = Object.fromEntries(tiles.map((t) => [t.plane, dot(point(t.plane), normal(t.plane))]));
      moved();
    },
    point,
    setTransferFunction(tf) {
      ownTf = tf;
      host.schedule();
    },
    draw(box, toDevice, interactive = false) {
      const v = volume();
      // One plane fills the box; three take the planes' places of today's 2 × 2 (the 3D view's is left black).
      const quarters = layoutViews({ layout: '2x2', main: '3d', maximised: null }, box.width, box.height);
      tiles.forEach((t) => {
        const q = tiles.length > 1 ? quarters.find((b) => b.view === t.plane)! : { ...box, x: 0, y: 0 };
        const at: ViewBox = { ...q, x: box.x + q.x, y: box.y + q.y };
        t.box = at;
        Object.assign(t.element.style, { left: `${at.x}px`, top: `${at.y}px`, width: `${at.width}px`, height: `${at.height}px` });
        if (!v) return;
        const rect = toDevice(at);
        renderer.renderSlice(
          { frame: frameAt(t, t.zoomPan, rect.width, rect.height), window: state.window, nearest: host.nearest() },
          rect,
        );
        drawPlaneOverlay(t.overlay, v, frameAt(t, t.zoomPan), point(t.plane), undefined, host.rotation());
      });
      const q = quarters.find((b) => b.view === '3d')!;
      at3d = { ...q, x: box.x + q.x, y: box.y + q.y };
      pane.draw3d(toDevice, interactive);
    },
    draw3d(toDevice, interactive) {
      if (view3d && at3d && volume()) view3d.draw(at3d, toDevice(at3d), interactive);
    },
    dispose() {
      for (const t of tiles) t.element.remove();
      view3d?.element.remove();
      renderer.dispose();
    },
  };
  /** The offset that keeps the first plane's view where it is as scrolling links again. */
  const relinked = () => {
    const first = tiles[0]!.plane;
    return relinkedOffset(host.crosshair(), state.offset, normal(first), held?.[first] ?? dot(point(first), normal(first)));
  };
  return pane;
}

const dot = (a: readonly number[], b: readonly number[]) => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;

/** A tile of the prior: its element with its title, named for tests and screen readers. */
function priorTile(testId: string, label: string, titleText: string, colour: string | null, role = 'application'): HTMLElement {
  const element = document.createElement('div');
  element.className = 'ws-view ws-prior';
  element.dataset['testid'] = testId;
  element.setAttribute('role', role);
  element.setAttribute('aria-label', label);
  if (role === 'application') element.tabIndex = 0;
  const title = document.createElement('div');
  title.className = 'ws-view-title';
  title.textContent = titleText;
  if (colour) title.style.borderLeft = `4px solid ${colour}`;
  element.append(title);
  return element;
}

/** The prior's 3D view: today's camera and parameters, its own transfer function or today's. */
interface Prior3d {
  element: HTMLElement;
  draw(at: ViewBox, rect: Rect, interactive: boolean): void;
}

function createPrior3d(renderer: Renderer, name: string, host: PriorHost, ownTf: () => TransferFunction | null): Prior3d {
  const element = priorTile(
    'prior-3d-view',
    `Prior study, ${name}, 3D rendering: it follows this study's 3D view (turn that one)`,
    `Prior · ${name} · 3D`,
    null,
    'img',
  );
  let shown: TransferFunction | null = null;
  return {
    element,
    draw(at, rect, interactive) {
      Object.assign(element.style, { left: `${at.x}px`, top: `${at.y}px`, width: `${at.width}px`, height: `${at.height}px` });
      const tf = ownTf() ?? host.transferFunction();
      if (tf !== shown) renderer.setTransferFunction([...tf]);
      shown = tf;
      renderer.setParams({ ...host.params() });
      renderer.setCamera(host.camera());
      renderer.render({ rect, scale: interactive ? 0.5 : 1 });
    },
  };
}
