import { orbit, panBy, zoomBy, type CameraState } from './camera';

/** What an input does to the camera: pure, so it is tested without a browser. */
export type CameraAction =
  { kind: 'orbit'; dx: number; dy: number } | { kind: 'pan'; dx: number; dy: number } | { kind: 'zoom'; factor: number };

/** Radians of orbit per pixel dragged, relative to the canvas height. */
const ORBIT_PER_HEIGHT = Math.PI;

/** Applies an action; pixel deltas are divided by the canvas height, so speed is resolution-free. */
export function applyAction(camera: CameraState, action: CameraAction, height: number): CameraState {
  if (action.kind === 'orbit') return orbit(camera, (action.dx / height) * ORBIT_PER_HEIGHT, (action.dy / height) * ORBIT_PER_HEIGHT);
  if (action.kind === 'pan') return panBy(camera, ((action.dx / height) * 2) / camera.zoom, ((-action.dy / height) * 2) / camera.zoom);
  return zoomBy(camera, action.factor);
}

/** The keyboard: arrows orbit, shift+arrows pan, + and - zoom. Null for keys it does not use. */
export function keyAction(key: string, shift: boolean): CameraAction | null {
  const step = 24;
  const moves: Record<string, [number, number]> = {
    ArrowLeft: [-step, 0],
    ArrowRight: [step, 0],
    ArrowUp: [0, -step],
    ArrowDown: [0, step],
  };
  const move = moves[key];
  if (move) return { kind: shift ? 'pan' : 'orbit', dx: move[0], dy: move[1] };
  if (key === '+' || key === '=') return { kind: 'zoom', factor: 1.1 };
  if (key === '-' || key === '_') return { kind: 'zoom', factor: 1 / 1.1 };
  return null;
}

/** Rolling frame-time statistics over a time window (the paper averaged over 5 s). */
export class FrameTimes {
  private samples: Array<[number, number]> = [];
  constructor(private readonly windowMs = 5000) {}

  add(at: number, ms: number): void {
    this.samples.push([at, ms]);
    while (this.samples.length && this.samples[0]![0] < at - this.windowMs) this.samples.shift();
  }

  /**
   * Frames per second the renderer sustains, from the frame times: now (the last frame) and over
   * the window (frames are drawn on demand, so the time between them says nothing).
   */
  summary(): { lastMs: number; averageMs: number; fps: number; averageFps: number; frames: number } {
    const n = this.samples.length;
    if (n === 0) return { lastMs: 0, averageMs: 0, fps: 0, averageFps: 0, frames: 0 };
    const lastMs = this.samples[n - 1]![1];
    const averageMs = this.samples.reduce((s, [, ms]) => s + ms, 0) / n;
    return { lastMs, averageMs, fps: lastMs > 0 ? 1000 / lastMs : 0, averageFps: averageMs > 0 ? 1000 / averageMs : 0, frames: n };
  }
}
