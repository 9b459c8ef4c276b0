import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../../contracts/montage';
import {
  DOUBLE_TAP_MS,
  LONG_PRESS_MS,
  longPress,
  NO_TOUCH,
  TOUCH_SLOP_PX,
  touchDown,
  touchMove,
  touchUp,
  type TouchAction,
  type TouchOutcome,
  type TouchState,
} from '../../../site/src/viewer/slice-touch';
import { pinchSliceView, ZOOM_LIMITS } from '../../../site/src/viewer/workspace-readout';
import {
  FITTED,
  patientToScreen,
  screenToPatient,
  sliceFrame,
  STANDARD_PLANES,
  turnPlanes,
  volumeCentre,
  type PatientGeometry,
  type SliceViewState,
} from '../../../site/src/raycaster/slice-geometry';

/** Runs events through the model, collecting every action. */
function run(events: Array<(s: TouchState) => TouchOutcome>): { state: TouchState; actions: TouchAction[] } {
  let state = NO_TOUCH;
  const actions: TouchAction[] = [];
  for (const e of events) {
    const out = e(state);
    state = out.state;
    actions.push(...out.actions);
  }
  return { state, actions };
}
const down = (id: number, x: number, y: number, time: number) => (s: TouchState) => touchDown(s, { id, x, y, time });
const move = (id: number, x: number, y: number, time: number) => (s: TouchState) => touchMove(s, { id, x, y, time });
const up =
  (id: number, x: number, y: number, time: number, cancelled = false) =>
  (s: TouchState) =>
    touchUp(s, { id, x, y, time }, cancelled);

describe('slice views by touch', () => {
  it('one finger: a tap presses and releases where it lifts; a drag presses where it went down, then follows', () => {
    expect(run([down(1, 50, 60, 0), up(1, 52, 61, 80)]).actions).toEqual([
      { kind: 'press', x: 52, y: 61 },
      { kind: 'release', x: 52, y: 61 },
    ]);
    const drag = run([
      down(1, 50, 60, 0),
      move(1, 50 + TOUCH_SLOP_PX / 2, 60, 20),
      move(1, 70, 60, 40),
      move(1, 80, 65, 60),
      up(1, 80, 65, 90),
    ]);
    expect(drag.actions).toEqual([
      { kind: 'press', x: 50, y: 60 },
      { kind: 'drag', x: 70, y: 60 },
      { kind: 'drag', x: 80, y: 65 },
      { kind: 'release', x: 80, y: 65 },
    ]);
  });

  it('two fingers pinch: the zoom is the ratio of their distances, about their midpoint, and moving together pans', () => {
    const { actions } = run([down(1, 100, 100, 0), down(2, 200, 100, 30), move(2, 250, 100, 60), move(1, 110, 120, 90)]);
    expect(actions[0]).toEqual({ kind: 'pinch', factor: 1.5, mid: { x: 175, y: 100 }, dx: 25, dy: 0 });
    const second = actions[1] as Extract<TouchAction, { kind: 'pinch' }>;
    expect(second.factor).toBeCloseTo(Math.hypot(140, 20) / 150, 12);
    expect(second.mid).toEqual({ x: 180, y: 110 });
    expect([second.dx, second.dy]).toEqual([5, 10]);
    // No press reached the view: a pinch never moves the crosshair or starts a mark.
    expect(actions.some((a) => a.kind === 'press')).toBe(false);
  });

  it('a second finger ends a drag under way where it was, and lifting the fingers of a pinch starts nothing', () => {
    const { actions } = run([
      down(1, 50, 50, 0),
      move(1, 80, 50, 20),
      down(2, 150, 50, 40),
      move(2, 170, 50, 60),
      up(2, 170, 50, 80),
      move(1, 90, 50, 100),
      up(1, 90, 50, 120),
    ]);
    expect(actions.map((a) => a.kind)).toEqual(['press', 'drag', 'release', 'pinch']);
    expect(actions[2]).toEqual({ kind: 'release', x: 80, y: 50 });
  });

  it('two quick taps in one place maximise (the second presses nothing); far apart or slow, each is a tap', () => {
    const double = run([down(1, 50, 50, 0), up(1, 50, 50, 60), down(2, 55, 52, 150), up(2, 55, 52, 200)]);
    expect(double.actions.map((a) => a.kind)).toEqual(['press', 'release', 'maximise']);
    const slow = run([
      down(1, 50, 50, 0),
      up(1, 50, 50, 60),
      down(2, 50, 50, 60 + DOUBLE_TAP_MS + 1),
      up(2, 50, 50, 60 + DOUBLE_TAP_MS + 50),
    ]);
    expect(slow.actions.filter((a) => a.kind === 'maximise')).toHaveLength(0);
    const far = run([down(1, 50, 50, 0), up(1, 50, 50, 60), down(2, 150, 50, 150), up(2, 150, 50, 200)]);
    expect(far.actions.filter((a) => a.kind === 'maximise')).toHaveLength(0);
  });

  it('a long press, then a drag, sets the window from where the finger went down; a finger that moved first is no long press', () => {
    const held = run([
      down(1, 50, 50, 0),
      (s) => longPress(s, LONG_PRESS_MS - 1),
      (s) => longPress(s, LONG_PRESS_MS),
      move(1, 90, 30, LONG_PRESS_MS + 100),
      up(1, 90, 30, LONG_PRESS_MS + 200),
    ]);
    expect(held.actions).toEqual([
      { kind: 'window', dx: 0, dy: 0, start: true },
      { kind: 'window', dx: 40, dy: -20, start: false },
    ]);
    const dragged = run([down(1, 50, 50, 0), move(1, 80, 50, 100), (s) => longPress(s, LONG_PRESS_MS + 10)]);
    expect(dragged.actions.some((a) => a.kind === 'window')).toBe(false);
  });

  it('a cancelled finger releases a drag under way and taps nothing', () => {
    expect(run([down(1, 50, 50, 0), up(1, 50, 50, 40, true)]).actions).toEqual([]);
    expect(run([down(1, 50, 50, 0), move(1, 80, 50, 20), up(1, 80, 50, 40, true)]).actions.at(-1)).toEqual({
      kind: 'release',
      x: 80,
      y: 50,
    });
  });
});

describe('a pinched slice view', () => {
  const g: PatientGeometry = {
    dims: [60, 50, 40],
    spacing: [0.8, 0.8, 1.5],
    axes: [
      [1, 0, 0],
      [0, 1, 0],
      [0, 0, 1],
    ],
    origin: [-20, -15, 10],
  };
  const crosshair: Vec3 = volumeCentre(g);
  const rotation = turnPlanes(STANDARD_PLANES, [0, 0, 1], 0.4);
  const frameAt = (view: SliceViewState) => sliceFrame(g, 'coronal', crosshair, view, 320, 240, rotation);

  it('keeps the patient point under the fingers under them as they spread and move', () => {
    const start: SliceViewState = { zoom: 1.3, pan: [4, -2] };
    const mid = { x: 210, y: 90 };
    const [dx, dy] = [12, -7];
    const held = screenToPatient(frameAt(start), mid.x - dx, mid.y - dy);
    const next = pinchSliceView(frameAt, start, 1.8, mid, dx, dy);
    expect(next.zoom).toBeCloseTo(1.3 * 1.8, 12);
    const at = patientToScreen(frameAt(next), held);
    expect(at.x).toBeCloseTo(mid.x, 9);
    expect(at.y).toBeCloseTo(mid.y, 9);
  });

  it('stays within the zoom limits, still holding the point', () => {
    const next = pinchSliceView(frameAt, FITTED, 1e6, { x: 100, y: 100 }, 0, 0);
    expect(next.zoom).toBe(ZOOM_LIMITS.max);
    const held = screenToPatient(frameAt(FITTED), 100, 100);
    const at = patientToScreen(frameAt(next), held);
    expect(at.x).toBeCloseTo(100, 9);
    expect(at.y).toBeCloseTo(100, 9);
  });
});
