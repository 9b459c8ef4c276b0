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
  sliceFrame,
  type PlaneRotation,
  type SliceFrame,
  type SliceViewState,
} from '../raycaster/slice-geometry';
import type { Rect } from '../raycaster/slice-plan';
import { priorPoint, relinkedOffset, todayPoint, type PriorState } from './prior-model';
import { bindSliceInput } from './slice-input';
import type { ViewBox } from './workspace-layout';
import { pinchSliceView, valueReadout, zoomSliceView } from './workspace-readout';
import { drawPlaneOverlay, PLANE_COLOURS, sliceOverlay } from './workspace-tiles';

/** What the prior asks of the workspace. */
export interface PriorHost {
  crosshair(): Vec3;
  setCrosshair(p: Vec3): void;
  rotation(): PlaneRotation;
  nearest(): boolean;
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
  /** The point the prior shows now (its frame, RAS mm). */
  point(): Vec3;
  /** Draws it into its rectangle of the drawing buffer and its box of the area (CSS pixels). */
  draw(rect: Rect, box: ViewBox): void;
  /** Its tile leaves the page and its renderer frees its textures. */
  dispose(): void;
}

export function createPriorPane(area: HTMLElement, renderer: Renderer, name: string, initial: PriorState, host: PriorHost): PriorPane {
  let state: PriorState = { ...initial, offset: [...initial.offset], window: [...initial.window] };
  let held: number | null = null;
  let zoomPan: SliceViewState = { ...FITTED };
  let box: ViewBox | null = null;
  const volume = (): LoadedVolume | null => renderer.volume;
  const normal = () => planeAxes(state.plane, host.rotation()).normal;
  const point = () => priorPoint(host.crosshair(), state.offset, normal(), held);
  const frameAt = (view: SliceViewState): SliceFrame =>
    sliceFrame(volume()!, state.plane, point(), view, box!.width, box!.height, host.rotation());

  let element = document.createElement('div');
  let overlay = sliceOverlay(state.plane, element);
  /** The tile for the prior's plane (made again when the plane changes: its lines are the other planes'). */
  const makeTile = () => {
    element.remove();
    element = document.createElement('div');
    element.className = 'ws-view ws-prior';
    element.dataset['testid'] = 'prior-view';
    element.setAttribute('role', 'application');
    element.setAttribute(
      'aria-label',
      `Prior study, ${name}, ${state.plane} slice: click or drag to move the crosshair, wheel or arrow keys to scroll, control-wheel to zoom, right-drag for its window`,
    );
    element.tabIndex = 0;
    const title = document.createElement('div');
    title.className = 'ws-view-title';
    title.textContent = `Prior · ${name}`;
    title.style.borderLeft = `4px solid ${PLANE_COLOURS[state.plane]}`;
    element.append(title);
    overlay = sliceOverlay(state.plane, element);
    // The prior follows today's planes; they are turned in today's views.
    for (const line of overlay.lines) line.handle.remove();
    bindInput();
    area.append(element);
  };
  const bindInput = () =>
    bindSliceInput(state.plane, element, {
      pointAt: (x, y) => (volume() && box ? screenToPatient(frameAt(zoomPan), x, y) : null),
      showValue: (p) => {
        const v = volume();
        overlay.value.textContent = v && p ? valueReadout(v, p, host.unit()) : '';
      },
      setCrosshair: (p) => host.setCrosshair(todayPoint(p, state.offset, host.crosshair(), normal(), held === null)),
      window: () => state.window,
      setWindow: (w) => pane.set({ window: w }),
      range: () => {
        const v = volume();
        return v ? v.domain.max - v.domain.min : null;
      },
      step: (voxels) => {
        const v = volume();
        if (!v) return;
        const along = voxels * axisAlong(v, normal()).stepMm;
        const p = host.crosshair();
        const n = normal();
        if (held === null) host.setCrosshair([p[0] + n[0] * along, p[1] + n[1] * along, p[2] + n[2] * along]);
        else {
          held += along;
          host.schedule();
          host.changed();
        }
      },
      zoom: (factor) => {
        zoomPan = zoomSliceView(zoomPan, factor);
        host.schedule();
      },
      pinch: (factor, mid, dx, dy) => {
        if (!volume() || !box) return;
        zoomPan = pinchSliceView(frameAt, zoomPan, factor, mid, dx, dy);
        host.schedule();
      },
      resetView: () => {
        zoomPan = { ...FITTED };
        host.schedule();
      },
      toggleMaximised: () => undefined,
    });
  makeTile();

  const pane: PriorPane = {
    renderer,
    get state() {
      return state;
    },
    get linked() {
      return held === null;
    },
    set(next) {
      const plane = next.plane && next.plane !== state.plane;
      state = { ...state, ...next };
      if (plane) [held, zoomPan] = [null, { ...FITTED }];
      if (plane) makeTile();
      host.schedule();
      host.changed();
    },
    setLinked(on) {
      if (on === (held === null)) return;
      const n = normal();
      if (on) [state, held] = [{ ...state, offset: relinkedOffset(host.crosshair(), state.offset, n, held!) }, null];
      else held = point().reduce((sum, c, k) => sum + c * n[k]!, 0);
      host.schedule();
      host.changed();
    },
    point,
    draw(rect, at) {
      box = at;
      Object.assign(element.style, { left: `${at.x}px`, top: `${at.y}px`, width: `${at.width}px`, height: `${at.height}px` });
      element.hidden = false;
      const v = volume();
      if (!v) return;
      const frame = frameAt(zoomPan);
      renderer.renderSlice(
        {
          frame: sliceFrame(v, state.plane, point(), zoomPan, rect.width, rect.height, host.rotation()),
          window: state.window,
          nearest: host.nearest(),
        },
        rect,
      );
      drawPlaneOverlay(overlay, v, frame, point(), undefined, host.rotation());
    },
    dispose() {
      element.remove();
      renderer.dispose();
    },
  };
  return pane;
}
