/**
 * The slice views' touch input as a pure model: one finger moves the crosshair (or draws with the
 * chosen mark tool) once it moves, or where it taps; two fingers pinch to zoom and move together
 * to pan; a double tap maximises; a long press, then a drag, sets the window. Nothing needs a
 * hover. The DOM layer (slice-input.ts) feeds it touch pointers and a timer, and carries out what
 * it returns.
 */

/** Pixels a finger may move and still be a tap or a long press. */
export const TOUCH_SLOP_PX = 8;
/** How long a still finger makes a long press (then a drag sets the window). */
export const LONG_PRESS_MS = 500;
/** Two taps this close in time and place are a double tap. */
export const DOUBLE_TAP_MS = 350;
export const DOUBLE_TAP_PX = 30;

interface Point {
  x: number;
  y: number;
}

/** What a finger is doing: not yet decided, moving the crosshair or drawing, setting the window, or part of a pinch. */
type Mode = 'pending' | 'point' | 'window' | 'pinch' | 'none';

export interface TouchState {
  /** Every finger down, at its last position. */
  pointers: ReadonlyMap<number, Point>;
  mode: Mode;
  /** Where and when the lone finger went down. */
  start: (Point & { time: number }) | null;
  /** The last tap, for a double tap. */
  lastTap: (Point & { time: number }) | null;
}

export const NO_TOUCH: TouchState = { pointers: new Map(), mode: 'none', start: null, lastTap: null };

/** What the view does: press, drag and release at a point (crosshair or tool), pinch, the window drag, maximise. */
export type TouchAction =
  | { kind: 'press' | 'drag' | 'release'; x: number; y: number }
  | { kind: 'pinch'; factor: number; mid: Point; dx: number; dy: number }
  | { kind: 'window'; dx: number; dy: number; start: boolean }
  | { kind: 'maximise' };

export interface TouchOutcome {
  state: TouchState;
  actions: TouchAction[];
}

export interface TouchSample extends Point {
  id: number;
  /** Milliseconds (any clock that only goes forward). */
  time: number;
}

const moved = (a: Point, b: Point) => Math.hypot(a.x - b.x, a.y - b.y) > TOUCH_SLOP_PX;

/** A finger went down. A second one turns whatever the first was doing into a pinch. */
export function touchDown(state: TouchState, p: TouchSample): TouchOutcome {
  const pointers = new Map(state.pointers).set(p.id, { x: p.x, y: p.y });
  if (pointers.size === 1) return { state: { ...state, pointers, mode: 'pending', start: { x: p.x, y: p.y, time: p.time } }, actions: [] };
  // A drawing or crosshair drag under way ends where it was before the pinch takes over.
  const first = state.pointers.values().next().value;
  const ending: TouchAction[] = state.mode === 'point' && first ? [{ kind: 'release', x: first.x, y: first.y }] : [];
  return { state: { ...state, pointers, mode: pointers.size === 2 ? 'pinch' : 'none', start: null }, actions: ending };
}

/** The long-press timer fired: a lone finger still where it went down starts the window drag. */
export function longPress(state: TouchState, time: number): TouchOutcome {
  const s = state.start;
  if (state.mode !== 'pending' || !s || state.pointers.size !== 1 || time - s.time < LONG_PRESS_MS) return { state, actions: [] };
  return { state: { ...state, mode: 'window' }, actions: [{ kind: 'window', dx: 0, dy: 0, start: true }] };
}

/** A finger moved. */
export function touchMove(state: TouchState, p: TouchSample): TouchOutcome {
  const last = state.pointers.get(p.id);
  if (!last) return { state, actions: [] };
  const pointers = new Map(state.pointers).set(p.id, { x: p.x, y: p.y });
  const next = { ...state, pointers };
  if (state.mode === 'pinch' && pointers.size === 2) {
    const [a, b] = [...state.pointers.values()] as [Point, Point];
    const [c, d] = [...pointers.values()] as [Point, Point];
    const before = Math.hypot(a.x - b.x, a.y - b.y);
    const after = Math.hypot(c.x - d.x, c.y - d.y);
    const mid = { x: (c.x + d.x) / 2, y: (c.y + d.y) / 2 };
    const factor = before > 0 && after > 0 ? after / before : 1;
    return { state: next, actions: [{ kind: 'pinch', factor, mid, dx: mid.x - (a.x + b.x) / 2, dy: mid.y - (a.y + b.y) / 2 }] };
  }
  const s = state.start;
  if (state.mode === 'window' && s) return { state: next, actions: [{ kind: 'window', dx: p.x - s.x, dy: p.y - s.y, start: false }] };
  if (state.mode === 'point') return { state: next, actions: [{ kind: 'drag', x: p.x, y: p.y }] };
  // A finger that moves before the long press is a drag from where it went down.
  if (state.mode === 'pending' && s && moved(s, p))
    return {
      state: { ...next, mode: 'point' },
      actions: [
        { kind: 'press', x: s.x, y: s.y },
        { kind: 'drag', x: p.x, y: p.y },
      ],
    };
  return { state: next, actions: [] };
}

/** A finger came up (`cancelled`: the browser took it away). A still, short touch is a tap; two close taps a double tap. */
export function touchUp(state: TouchState, p: TouchSample, cancelled: boolean): TouchOutcome {
  const pointers = new Map(state.pointers);
  pointers.delete(p.id);
  // The other finger of a pinch lifts later: it starts nothing.
  const rest = { ...state, pointers, mode: 'none' as const, start: null };
  if (cancelled) return { state: { ...rest, lastTap: null }, actions: state.mode === 'point' ? [{ kind: 'release', x: p.x, y: p.y }] : [] };
  if (state.mode === 'point') return { state: rest, actions: [{ kind: 'release', x: p.x, y: p.y }] };
  if (state.mode !== 'pending') return { state: rest, actions: [] };
  const t = state.lastTap;
  if (t && p.time - t.time <= DOUBLE_TAP_MS && Math.hypot(p.x - t.x, p.y - t.y) <= DOUBLE_TAP_PX)
    return { state: { ...rest, lastTap: null }, actions: [{ kind: 'maximise' }] };
  return {
    state: { ...rest, lastTap: { x: p.x, y: p.y, time: p.time } },
    actions: [
      { kind: 'press', x: p.x, y: p.y },
      { kind: 'release', x: p.x, y: p.y },
    ],
  };
}
