import { standardView, type CameraState, type StandardView } from '../camera';
import { applyAction, FrameTimes, keyAction, type CameraAction } from '../interaction';
import type { MontageManifest } from '../../../../contracts/montage';
import type { RenderParams } from '../render-params';
import { createRenderer, type LoadedVolume, type Renderer } from '../renderer';
import type { Rect } from '../slice-plan';
import type { TransferFunction } from '../transfer-function';

/** Scale of the resolution while the user drags, and how long after the last input full quality returns. */
export const INTERACTIVE_SCALE = 0.5;
export const SETTLE_MS = 150;

export interface InteractiveView {
  readonly renderer: Renderer;
  setMontage(manifest: MontageManifest, pages: ImageBitmap[]): void;
  /** After the renderer took a new volume itself (Renderer.beginMontage): kept for a lost context, and drawn. */
  volumeChanged(): void;
  setTransferFunction(tf: TransferFunction): void;
  setParams(params: Partial<RenderParams>): void;
  setCamera(camera: CameraState): void;
  view(name: StandardView): void;
  /** The transfer function last set. */
  readonly transferFunction: TransferFunction;
  /** Frame statistics over the last five seconds. */
  frames(): ReturnType<FrameTimes['summary']> & { interactive: boolean };
  /** Draws now (at full quality unless the user is dragging). */
  redraw(): void;
  /** Draws at the next animation frame (once, however often it is asked). */
  schedule(): void;
  dispose(): void;
}

/**
 * The thin DOM layer around a renderer: mouse, touch and keyboard camera control, reduced
 * resolution while dragging and full quality once input stops, HiDPI and resizing, and recovery
 * from a lost WebGL context (everything is uploaded again).
 */
export interface InteractiveViewEvents {
  /** After every drawn frame, with the statistics. */
  onFrame?: (stats: ReturnType<InteractiveView['frames']>) => void;
  /** After anything the view shows changed: camera (by the user or the page), parameters, transfer function. */
  onChange?: () => void;
  /** A right-drag on the view, in CSS pixels (the page uses it for window/level); `start` on pointer down. */
  onRightDrag?: (drag: { dx: number; dy: number; start: boolean }) => void;
  /** A left click that did not drag, in CSS pixels from the input element's top-left (3D picking). */
  onClick?: (x: number, y: number) => void;
  /** After a lost context came back and everything was uploaded again (other views on the canvas redraw). */
  onRestored?: () => void;
}

/** Where the view lives when it shares its canvas with others (the reading workspace). */
export interface ViewPlacement {
  /** The element that takes the pointer and keys (default: the canvas). */
  input?: HTMLElement;
  /** The view's rectangle of the drawing buffer, or null while it is not shown (default: all of it). */
  rect?: () => Rect | null;
  /** Whether the view sizes the canvas to its CSS box (default true; the workspace does it itself). */
  sizesCanvas?: boolean;
}

export function createInteractiveView(
  canvas: HTMLCanvasElement,
  events: InteractiveViewEvents = {},
  placement: ViewPlacement = {},
): InteractiveView {
  const input = placement.input ?? canvas;
  const onFrame = events.onFrame ?? (() => undefined);
  const changed = () => events.onChange?.();
  let renderer = createRenderer(canvas);
  // What a restored context is given again: the codes the renderer holds in JavaScript anyway.
  let source: { volume: LoadedVolume; notice: string | null; budget: number } | null = null;
  const keep = () => {
    const volume = renderer.volume;
    source = volume ? { volume, notice: renderer.notice, budget: renderer.limits().budgetBytes } : null;
  };
  let tf: TransferFunction = [];
  let params: Partial<RenderParams> = {};
  let camera: CameraState = standardView('anterior');
  let interactive = false;
  let settleTimer: ReturnType<typeof setTimeout> | undefined;
  let pending = 0;
  let lost = false;
  const times = new FrameTimes();

  const pixel = new Uint8Array(4);
  const draw = () => {
    pending = 0;
    if (lost) return;
    const rect = placement.rect ? placement.rect() : undefined;
    if (rect === null) return;
    const started = performance.now();
    renderer.render({ scale: interactive ? INTERACTIVE_SCALE : 1, ...(rect ? { rect } : {}) });
    // A 1-pixel read waits for the GPU, so the time is the frame's, not just its submission.
    renderer.gl.readPixels(0, 0, 1, 1, renderer.gl.RGBA, renderer.gl.UNSIGNED_BYTE, pixel);
    times.add(performance.now(), performance.now() - started);
    onFrame({ ...times.summary(), interactive });
  };
  const schedule = () => {
    if (!pending) pending = requestAnimationFrame(draw);
  };
  const act = (action: CameraAction) => {
    camera = applyAction(camera, action, input.clientHeight || canvas.height);
    renderer.setCamera(camera);
    changed();
    interactive = true;
    clearTimeout(settleTimer);
    settleTimer = setTimeout(() => {
      interactive = false;
      schedule();
    }, SETTLE_MS);
    schedule();
  };

  const resize = () => {
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(canvas.clientWidth * ratio));
    const height = Math.max(1, Math.round(canvas.clientHeight * ratio));
    if (canvas.width !== width || canvas.height !== height) {
      canvas.width = width;
      canvas.height = height;
      schedule();
    }
  };
  const observer = typeof ResizeObserver === 'undefined' || placement.sizesCanvas === false ? null : new ResizeObserver(resize);
  observer?.observe(canvas);

  const pointers = new Map<number, { x: number; y: number }>();
  let press: { x: number; y: number; moved: boolean } | null = null;
  const onPointerDown = (e: PointerEvent) => {
    press = e.button === 0 && pointers.size === 0 ? { x: e.clientX, y: e.clientY, moved: false } : null;
    try {
      input.setPointerCapture(e.pointerId);
    } catch {
      // Not an active pointer (a synthetic event): dragging still works while over the canvas.
    }
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    if (e.button === 2) events.onRightDrag?.({ dx: 0, dy: 0, start: true });
  };
  const onPointerMove = (e: PointerEvent) => {
    const last = pointers.get(e.pointerId);
    if (!last) return;
    const dx = e.clientX - last.x;
    const dy = e.clientY - last.y;
    if (press && Math.hypot(e.clientX - press.x, e.clientY - press.y) > 3) press.moved = true;
    // A press that has not moved yet is still a click, not a drag.
    if (press && !press.moved) return;
    if (pointers.size === 2) {
      // Two fingers: pinch zooms, moving together pans.
      const [a, b] = [...pointers.values()];
      const before = Math.hypot(a!.x - b!.x, a!.y - b!.y);
      pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
      const [c, d] = [...pointers.values()];
      const after = Math.hypot(c!.x - d!.x, c!.y - d!.y);
      if (before > 0 && after > 0) act({ kind: 'zoom', factor: after / before });
      act({ kind: 'pan', dx: dx / 2, dy: dy / 2 });
      return;
    }
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    // Right-drag is left to the page (window/level); middle or shift-drag pans; left-drag orbits.
    if (e.buttons & 2) {
      events.onRightDrag?.({ dx, dy, start: false });
      return;
    }
    act({ kind: e.shiftKey || e.buttons & 4 ? 'pan' : 'orbit', dx, dy });
  };
  const onPointerUp = (e: PointerEvent) => {
    pointers.delete(e.pointerId);
    if (press && !press.moved && e.type === 'pointerup' && events.onClick) {
      const box = input.getBoundingClientRect();
      events.onClick(e.clientX - box.left, e.clientY - box.top);
    }
    press = null;
  };
  const onWheel = (e: WheelEvent) => {
    e.preventDefault();
    act({ kind: 'zoom', factor: Math.exp(-e.deltaY / 500) });
  };
  const onKey = (e: KeyboardEvent) => {
    const action = keyAction(e.key, e.shiftKey);
    if (!action) return;
    e.preventDefault();
    act(action);
  };
  const onLost = (e: Event) => {
    e.preventDefault();
    lost = true;
  };
  const onRestored = () => {
    lost = false;
    renderer = createRenderer(canvas);
    if (source) {
      renderer.setBudget(source.budget);
      renderer.restoreVolume(source.volume, source.notice);
    }
    renderer.setTransferFunction(tf);
    renderer.setParams(params);
    renderer.setCamera(camera);
    schedule();
    events.onRestored?.();
  };
  if (!input.hasAttribute('tabindex')) input.tabIndex = 0;
  input.style.touchAction = 'none';
  input.addEventListener('pointerdown', onPointerDown);
  input.addEventListener('pointermove', onPointerMove);
  input.addEventListener('pointerup', onPointerUp);
  input.addEventListener('pointercancel', onPointerUp);
  input.addEventListener('wheel', onWheel, { passive: false });
  input.addEventListener('keydown', onKey);
  input.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('webglcontextlost', onLost);
  canvas.addEventListener('webglcontextrestored', onRestored);

  return {
    get renderer() {
      return renderer;
    },
    setMontage(manifest, pages) {
      renderer.setMontage(manifest, pages);
      keep();
      schedule();
    },
    volumeChanged() {
      keep();
      schedule();
    },
    get transferFunction() {
      return tf;
    },
    setTransferFunction(next) {
      tf = next;
      renderer.setTransferFunction(next);
      changed();
      schedule();
    },
    setParams(next) {
      params = { ...params, ...next };
      renderer.setParams(next);
      changed();
      schedule();
    },
    setCamera(next) {
      camera = next;
      renderer.setCamera(next);
      changed();
      schedule();
    },
    view(name) {
      this.setCamera(standardView(name, camera.projection));
    },
    frames: () => ({ ...times.summary(), interactive }),
    redraw: draw,
    schedule,
    dispose() {
      observer?.disconnect();
      clearTimeout(settleTimer);
      if (pending) cancelAnimationFrame(pending);
      renderer.dispose();
    },
  };
}
