/**
 * The 3D view's pointers as a pure model: which presses are clicks and which are drags, what a
 * drag does (left orbits, shift or middle pans, right is the page's window/level), and two fingers
 * (pinch zooms, moving together pans). The DOM layer (dom/interactive-view.ts) feeds it pointer
 * events and carries out what it returns.
 */
import type { CameraAction } from './interaction';

/** Pixels a press may move and still be a click. */
export const CLICK_SLOP_PX = 3;

export interface GestureState {
  /** Every pointer down, at its last position. */
  pointers: ReadonlyMap<number, { x: number; y: number }>;
  /** A lone left press that may still be a click. */
  press: { x: number; y: number; moved: boolean } | null;
}

export const NO_GESTURE: GestureState = { pointers: new Map(), press: null };

/** What a pointer event does: camera actions, the page's right-drag (with `start` on the press), a click. */
export interface GestureOutcome {
  state: GestureState;
  actions: CameraAction[];
  rightDrag?: { dx: number; dy: number; start: boolean };
  click?: { x: number; y: number };
}

export interface PointerSample {
  id: number;
  x: number;
  y: number;
}

const withPointer = (state: GestureState, p: PointerSample) => new Map(state.pointers).set(p.id, { x: p.x, y: p.y });

/** A pointer went down with this button (0 left, 1 middle, 2 right). */
export function pointerDown(state: GestureState, p: PointerSample, button: number): GestureOutcome {
  const press = button === 0 && state.pointers.size === 0 ? { x: p.x, y: p.y, moved: false } : null;
  const next = { pointers: withPointer(state, p), press };
  return { state: next, actions: [], ...(button === 2 ? { rightDrag: { dx: 0, dy: 0, start: true } } : {}) };
}

/** A pointer moved, with these buttons held (a bit mask: 1 left, 2 right, 4 middle) and Shift or not. */
export function pointerMove(state: GestureState, p: PointerSample, buttons: number, shift: boolean): GestureOutcome {
  const last = state.pointers.get(p.id);
  if (!last) return { state, actions: [] };
  const dx = p.x - last.x;
  const dy = p.y - last.y;
  const moved = state.press ? state.press.moved || Math.hypot(p.x - state.press.x, p.y - state.press.y) > CLICK_SLOP_PX : false;
  const press = state.press ? { ...state.press, moved } : null;
  // A press that has not moved yet is still a click, not a drag.
  if (press && !press.moved) return { state: { ...state, press }, actions: [] };
  const pointers = withPointer(state, p);
  const next = { pointers, press };
  if (state.pointers.size === 2) {
    // Two fingers: pinch zooms, moving together pans.
    const [a, b] = [...state.pointers.values()];
    const [c, d] = [...pointers.values()];
    const before = Math.hypot(a!.x - b!.x, a!.y - b!.y);
    const after = Math.hypot(c!.x - d!.x, c!.y - d!.y);
    const zoom: CameraAction[] = before > 0 && after > 0 ? [{ kind: 'zoom', factor: after / before }] : [];
    return { state: next, actions: [...zoom, { kind: 'pan', dx: dx / 2, dy: dy / 2 }] };
  }
  // Right-drag is left to the page (window/level); middle or shift-drag pans; left-drag orbits.
  if (buttons & 2) return { state: next, actions: [], rightDrag: { dx, dy, start: false } };
  return { state: next, actions: [{ kind: shift || buttons & 4 ? 'pan' : 'orbit', dx, dy }] };
}

/** A pointer came up (`cancelled`: the browser took it away); a lone left press that never moved is a click there. */
export function pointerUp(state: GestureState, p: PointerSample, cancelled: boolean): GestureOutcome {
  const pointers = new Map(state.pointers);
  pointers.delete(p.id);
  const click = state.press && !state.press.moved && !cancelled ? { click: { x: p.x, y: p.y } } : {};
  return { state: { pointers, press: null }, actions: [], ...click };
}
