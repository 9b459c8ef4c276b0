/**
 * The slice views' input: the left button moves the crosshair (or drives the active drawing tool),
 * the right button drags the view's window, the wheel and keys step along the normal or zoom, a
 * double-click maximises. Each view keeps its own drag state; what happens is the workspace's.
 */
import type { Vec3 } from '../../../contracts/montage';
import type { SliceViewName } from '../../../contracts/view-types';
import type { SlicePlane } from '../raycaster/slice-geometry';
import { dragSliceWindow } from './slice-windows';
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
  e.addEventListener('pointerdown', (ev) => {
    e.focus();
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
    if (drag?.tool) {
      const { x, y } = local(ev);
      const p = host.pointAt(x, y);
      if (p) host.tool!.release(plane!, p);
    }
    end();
  });
  e.addEventListener('pointercancel', end);
  e.addEventListener('pointerleave', () => host.showValue(null));
  e.addEventListener('contextmenu', (ev) => ev.preventDefault());
  // While a drawing tool is chosen, clicks belong to it: a quick second click does not maximise.
  e.addEventListener('dblclick', () => {
    if (!host.tool?.active()) host.toggleMaximised();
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
