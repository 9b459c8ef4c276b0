import { standardView, type CameraState, type StandardView } from '../camera';
import { applyAction, FrameTimes, type CameraAction } from '../interaction';
import type { MontageManifest } from '../../../../contracts/montage';
import type { RenderParams } from '../render-params';
import type { DecodedPage } from '../page-decode';
import { createRenderer, type LoadedVolume, type Renderer } from '../renderer';
import type { Rect } from '../slice-plan';
import type { TransferFunction } from '../transfer-function';
import { bindViewInput } from './view-input';

/** Scale of the resolution while the user drags, and how long after the last input full quality returns. */
export const INTERACTIVE_SCALE = 0.5;
export const SETTLE_MS = 150;

export interface InteractiveView {
  readonly renderer: Renderer;
  setMontage(manifest: MontageManifest, pages: DecodedPage[]): void;
  /** After the renderer took a new volume itself (Renderer.beginMontage): kept for a lost context, and drawn. */
  volumeChanged(): void;
  /**
   * How a volume held only in its textures is loaded again into the new renderer after a lost
   * context (its pages streamed again); the view draws once it is in.
   */
  setReload(reload: () => Promise<unknown>): void;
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

/**
 * A restored context's renderer given the volume again: the codes where they were held in
 * JavaScript, else the study loaded again (`reload`); a reload that fails leaves the view empty.
 */
async function giveVolumeAgain(
  renderer: Renderer,
  source: { volume: LoadedVolume; notice: string | null; budget: number } | null,
  reload: (() => Promise<unknown>) | null,
): Promise<void> {
  if (!source) return;
  renderer.setBudget(source.budget);
  if (source.volume.codes) renderer.restoreVolume(source.volume, source.notice);
  else await reload?.().catch((err: unknown) => console.error('the study could not be loaded again', err));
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
  // What a restored context is given again: the codes where the renderer holds them in JavaScript;
  // a montage held only in its textures is loaded again (`reload`).
  let source: { volume: LoadedVolume; notice: string | null; budget: number } | null = null;
  let reload: (() => Promise<unknown>) | null = null;
  const keep = () => {
    const volume = renderer.volume;
    source = volume ? { volume, notice: renderer.notice, budget: renderer.limits().budgetBytes } : null;
  };
  // What the view shows, as it was set (a restored context is given it again).
  const shown: { tf: TransferFunction; params: Partial<RenderParams>; camera: CameraState } = {
    tf: [],
    params: {},
    camera: standardView('anterior'),
  };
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
    shown.camera = applyAction(shown.camera, action, input.clientHeight || canvas.height);
    renderer.setCamera(shown.camera);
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

  bindViewInput(input, { act, rightDrag: events.onRightDrag, click: events.onClick });
  const onLost = (e: Event) => {
    e.preventDefault();
    lost = true;
  };
  const onRestored = () => {
    lost = false;
    renderer = createRenderer(canvas);
    renderer.setTransferFunction(shown.tf);
    renderer.setParams(shown.params);
    renderer.setCamera(shown.camera);
    void giveVolumeAgain(renderer, source, reload).then(() => {
      keep();
      schedule();
      events.onRestored?.();
    });
  };
  canvas.addEventListener('webglcontextlost', onLost);
  canvas.addEventListener('webglcontextrestored', onRestored);

  return {
    get renderer() {
      return renderer;
    },
    setMontage(manifest, pages) {
      renderer.setMontage(manifest, pages);
      reload = async () => renderer.setMontage(manifest, pages);
      keep();
      schedule();
    },
    setReload(next) {
      reload = next;
    },
    volumeChanged() {
      keep();
      schedule();
    },
    get transferFunction() {
      return shown.tf;
    },
    setTransferFunction(next) {
      shown.tf = next;
      renderer.setTransferFunction(next);
      changed();
      schedule();
    },
    setParams(next) {
      shown.params = { ...shown.params, ...next };
      renderer.setParams(next);
      changed();
      schedule();
    },
    setCamera(next) {
      shown.camera = next;
      renderer.setCamera(next);
      changed();
      schedule();
    },
    view(name) {
      this.setCamera(standardView(name, shown.camera.projection));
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
