/**
 * The slice views' input: the left button moves the crosshair (or drives the active drawing tool),
 * the right button drags the view's window, the wheel and keys step along the normal or zoom, a
 * double-click maximises; by touch, as slice-touch.ts decides (one finger, pinch and pan, double
 * tap, long press then drag). Each view keeps its own drag state; what happens is the workspace's.
 */
import type { Vec3 } from '../../../contracts/montage';
import type { SliceViewName } from '../../../contracts/view-types';
import type { SlicePlane } from '../raycaster/slice-geometry';
import { dragSliceWindow } from './slice-windows';
import { LONG_PRESS_MS, longPress, NO_TOUCH, touchDown, touchMove, touchUp, type TouchAction, type TouchOutcome } from './slice-touch';
import { sliceKeyAction, wheelStep } from './workspace-readout';

/** A drawing tool's side of the slice views (marks): press, drag and release at patient points. */
export interface SliceTool {
  active(): boolean;
  press(plane: SlicePlane, p: Vec3): void;
  drag(plane: SlicePlane, p: Vec3): void;
  release(plane: SlicePlane, p: Vec3): void;
}

/** What the input asks of the workspace for one view. */
export interface SliceInputHost {
  /** The patient point under a CSS pixel of the view, or null (no volume, or between montage tiles). */
  pointAt(x: number, y: number): Vec3 | null;
  /** The value readout for a point under the pointer ('' to clear it). */
  showValue(p: Vec3 | null): void;
  setCrosshair(p: Vec3): void;
  /** The view's window now, and a new one. */
  window(): [number, number];
  setWindow(window: [number, number]): void;
  /** The physical range of the study's values (null without a volume): a window drag's scale. */
  range(): number | null;
  /** Steps the crosshair along the plane's normal, in voxels. */
  step(voxels: number): void;
  zoom(factor: number): void;
  /** Two fingers: zoom by `factor` about their midpoint (CSS pixels), which moved by (dx, dy). */
  pinch(factor: number, mid: { x: number; y: number }, dx: number, dy: number): void;
  /** Back to the fitted view. */
  resetView(): void;
  toggleMaximised(): void;
  tool?: SliceTool | undefined;
}

interface Drag {
  button: number;
  x: number;
  y: number;
  window: [number, number];
  tool: boolean;
}

/** Binds one slice view's element (the montage takes no tool, wheel or keys). */
export function bindSliceInput(name: SliceViewName, e: HTMLElement, host: SliceInputHost): void {
  const local = (ev: { clientX: number; clientY: number }) => {
    const box = e.getBoundingClientRect();
    return { x: ev.clientX - box.left, y: ev.clientY - box.top };
  };
  const plane = name === 'slices' ? null : name;
  let drag: Drag | null = null;
  const touch = bindTouch(plane, e, host);
  e.addEventListener('pointerdown', (ev) => {
    e.focus();
    if (ev.pointerType === 'touch') return touch.down(ev, local(ev));
    try {
      e.setPointerCapture(ev.pointerId);
    } catch {
      // A synthetic event: the drag still works while over the view.
    }
    drag = { button: ev.button, ...local(ev), window: host.window(), tool: ev.button === 0 && !!plane && !!host.tool?.active() };
    if (ev.button !== 0) return;
    const p = host.pointAt(drag.x, drag.y);
    if (p && drag.tool) host.tool!.press(plane!, p);
    else if (p) host.setCrosshair(p);
  });
  e.addEventListener('pointermove', (ev) => {
    if (ev.pointerType === 'touch') return touch.move(ev, local(ev));
    const { x, y } = local(ev);
    const p = host.pointAt(x, y);
    host.showValue(p);
    if (!drag) return;
    if (drag.button === 0 && p && drag.tool) host.tool!.drag(plane!, p);
    else if (drag.button === 0 && p && plane) host.setCrosshair(p);
    const range = host.range();
    if (drag.button === 2 && range !== null) host.setWindow(dragSliceWindow(drag.window, x - drag.x, y - drag.y, range));
  });
  const end = () => (drag = null);
  e.addEventListener('pointerup', (ev) => {
    if (ev.pointerType === 'touch') return touch.up(ev, local(ev), false);
    if (drag?.tool) {
      const { x, y } = local(ev);
      const p = host.pointAt(x, y);
      if (p) host.tool!.release(plane!, p);
    }
    end();
  });
  e.addEventListener('pointercancel', (ev) => (ev.pointerType === 'touch' ? touch.up(ev, local(ev), true) : end()));
  e.addEventListener('pointerleave', () => host.showValue(null));
  e.addEventListener('contextmenu', (ev) => ev.preventDefault());
  // While a drawing tool is chosen, clicks belong to it: a quick second click does not maximise.
  e.addEventListener('dblclick', () => {
    // A double tap is the touch model's (a browser may also make a dblclick of it).
    if (!host.tool?.active() && !touch.recent()) host.toggleMaximised();
  });
  if (!plane) return;
  e.addEventListener(
    'wheel',
    (ev) => {
      ev.preventDefault();
      if (ev.ctrlKey) host.zoom(Math.exp(-ev.deltaY / 300));
      else host.step(wheelStep(ev.deltaY, ev.shiftKey));
    },
    { passive: false },
  );
  e.addEventListener('keydown', (ev) => {
    const action = sliceKeyAction(ev.key);
    if (!action) return;
    if ('step' in action) host.step(action.step);
    else if ('zoom' in action) host.zoom(action.zoom);
    else host.resetView();
    ev.preventDefault();
  });
}

/** Touch pointers through the pure model, with its long-press timer; what it decides is carried out on the host. */
function bindTouch(plane: SlicePlane | null, e: HTMLElement, host: SliceInputHost) {
  let state = NO_TOUCH;
  let timer: ReturnType<typeof setTimeout> | undefined;
  let lastTouch = -Infinity;
  let drawing = false;
  let windowStart: [number, number] = host.window();
  const act = (a: TouchAction) => {
    if (a.kind === 'maximise') return host.toggleMaximised();
    if (a.kind === 'pinch') return plane ? host.pinch(a.factor, a.mid, a.dx, a.dy) : undefined;
    if (a.kind === 'window') {
      // The view says a long press took hold (data-touch="window"), until the finger lifts.
      if (a.start) [windowStart, e.dataset['touch']] = [host.window(), 'window'];
      const range = host.range();
      if (!a.start && range !== null) host.setWindow(dragSliceWindow(windowStart, a.dx, a.dy, range));
      return;
    }
    const p = host.pointAt(a.x, a.y);
    host.showValue(a.kind === 'release' ? null : p);
    if (!p) return;
    if (a.kind === 'press') drawing = !!plane && !!host.tool?.active();
    if (drawing) host.tool![a.kind](plane!, p);
    else if (a.kind === 'press' || (a.kind === 'drag' && plane)) host.setCrosshair(p);
    if (a.kind === 'release') drawing = false;
  };
  const carry = (outcome: TouchOutcome) => {
    state = outcome.state;
    for (const a of outcome.actions) act(a);
  };
  const sample = (ev: PointerEvent, at: { x: number; y: number }) => ({ id: ev.pointerId, ...at, time: ev.timeStamp });
  return {
    down(ev: PointerEvent, at: { x: number; y: number }) {
      lastTouch = performance.now();
      carry(touchDown(state, sample(ev, at)));
      clearTimeout(timer);
      if (state.pointers.size === 1) timer = setTimeout(() => carry(longPress(state, state.start!.time + LONG_PRESS_MS)), LONG_PRESS_MS);
    },
    move(ev: PointerEvent, at: { x: number; y: number }) {
      lastTouch = performance.now();
      carry(touchMove(state, sample(ev, at)));
    },
    up(ev: PointerEvent, at: { x: number; y: number }, cancelled: boolean) {
      lastTouch = performance.now();
      clearTimeout(timer);
      carry(touchUp(state, sample(ev, at), cancelled));
      if (!state.pointers.size) delete e.dataset['touch'];
    },
    /** Whether a finger touched the view in the last second. */
    recent: () => performance.now() - lastTouch < 1000,
  };
}
