import { describe, expect, it } from 'vitest';
import { CLICK_SLOP_PX, NO_GESTURE, pointerDown, pointerMove, pointerUp } from '../../../site/src/raycaster/pointer-gestures';

const at = (id: number, x: number, y: number) => ({ id, x, y });

describe('the 3D view’s pointer gestures', () => {
  it('a left press that does not move past the slop is a click where it comes up; a cancelled one is not', () => {
    let out = pointerDown(NO_GESTURE, at(1, 100, 100), 0);
    out = pointerMove(out.state, at(1, 100 + CLICK_SLOP_PX, 100), 1, false);
    expect(out.actions).toEqual([]);
    expect(pointerUp(out.state, at(1, 102, 101), false).click).toEqual({ x: 102, y: 101 });
    expect(pointerUp(out.state, at(1, 102, 101), true).click).toBeUndefined();
  });

  it('once past the slop a left drag orbits by each move, and its release is no click', () => {
    let out = pointerDown(NO_GESTURE, at(1, 0, 0), 0);
    out = pointerMove(out.state, at(1, 10, 0), 1, false);
    expect(out.actions).toEqual([{ kind: 'orbit', dx: 10, dy: 0 }]);
    out = pointerMove(out.state, at(1, 12, 5), 1, false);
    expect(out.actions).toEqual([{ kind: 'orbit', dx: 2, dy: 5 }]);
    // Back within the slop of the press: still a drag.
    out = pointerMove(out.state, at(1, 1, 0), 1, false);
    expect(out.actions).toEqual([{ kind: 'orbit', dx: -11, dy: -5 }]);
    expect(pointerUp(out.state, at(1, 1, 0), false).click).toBeUndefined();
    expect(pointerUp(out.state, at(1, 1, 0), false).state).toEqual(NO_GESTURE);
  });

  it('shift or the middle button pans; the right button is the page’s drag, started on the press', () => {
    const left = pointerDown(NO_GESTURE, at(1, 0, 0), 0).state;
    expect(pointerMove(left, at(1, 8, 0), 1, true).actions).toEqual([{ kind: 'pan', dx: 8, dy: 0 }]);
    const middle = pointerDown(NO_GESTURE, at(1, 0, 0), 1);
    expect(middle.state.press).toBeNull();
    expect(pointerMove(middle.state, at(1, 1, 2), 4, false).actions).toEqual([{ kind: 'pan', dx: 1, dy: 2 }]);
    const right = pointerDown(NO_GESTURE, at(1, 0, 0), 2);
    expect(right.rightDrag).toEqual({ dx: 0, dy: 0, start: true });
    const moved = pointerMove(right.state, at(1, 3, -4), 2, false);
    expect(moved).toMatchObject({ actions: [], rightDrag: { dx: 3, dy: -4, start: false } });
    expect(pointerUp(moved.state, at(1, 3, -4), false).click).toBeUndefined();
  });

  it('two fingers: spreading zooms by the ratio of their distances, moving pans by half of the move', () => {
    let state = pointerDown(NO_GESTURE, at(1, 0, 0), 0).state;
    state = pointerDown(state, at(2, 100, 0), 0).state;
    expect(state.press).toBeNull();
    const out = pointerMove(state, at(2, 200, 0), 1, false);
    expect(out.actions).toEqual([
      { kind: 'zoom', factor: 2 },
      { kind: 'pan', dx: 50, dy: 0 },
    ]);
    expect(pointerUp(pointerUp(out.state, at(1, 0, 0), false).state, at(2, 0, 0), false).state.pointers.size).toBe(0);
  });

  it('moves of a pointer it never saw go down do nothing', () => {
    expect(pointerMove(NO_GESTURE, at(9, 5, 5), 1, false)).toEqual({ state: NO_GESTURE, actions: [] });
  });
});
