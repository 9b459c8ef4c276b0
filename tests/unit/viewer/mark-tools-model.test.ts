import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../../contracts/montage';
import { closePolygon, drag, dropPolygon, IDLE, press, release, surface, type ToolState } from '../../../site/src/viewer/mark-tools-model';

const RED = '#ff0000';
/** Patient mm drawn 1:1 as pixels on every plane (x and y of the point). */
const flat = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[1] - b[1]);
const offscreen = () => null;

describe('the ruler and the ellipse region', () => {
  it('a ruler is pressed, dragged (the status says its length) and saved on release', () => {
    let out = press(IDLE, 'ruler', 'axial', [0, 0, 5], RED, flat);
    expect(out.state.draft).toEqual({
      kind: 'ruler',
      points: [
        [0, 0, 5],
        [0, 0, 5],
      ],
      plane: null,
      colour: RED,
    });
    out = drag(out.state, 'axial', [3, 4, 5]);
    expect(out.status).toBe('Ruler: 5.0 mm');
    expect(out.state.draft!.points).toEqual([
      [0, 0, 5],
      [3, 4, 5],
    ]);
    out = release(out.state, 'ruler', 'axial', [6, 8, 5]);
    expect(out.save).toEqual({
      kind: 'ruler',
      points: [
        [0, 0, 5],
        [6, 8, 5],
      ],
      plane: null,
    });
    expect(out.state).toEqual(IDLE);
  });

  it('an ellipse keeps its plane; a drag on another plane is ignored; a click without a drag saves nothing and says why', () => {
    let out = press(IDLE, 'ellipse', 'coronal', [1, 2, 3], RED, flat);
    expect(out.state.draft!.plane).toBe('coronal');
    const before = out.state;
    expect(drag(before, 'axial', [9, 9, 9]).state).toBe(before);
    out = release(before, 'ellipse', 'coronal', [1.2, 2, 3]);
    expect(out.save).toBeUndefined();
    expect(out.status).toBe('Drag from the centre of the region outwards.');
    expect(out.state.draft).toBeNull();
    expect(release(press(IDLE, 'ruler', 'axial', [0, 0, 0], RED, flat).state, 'ruler', 'axial', [0.1, 0, 0]).status).toBe(
      'Drag from one end of the ruler to the other.',
    );
    expect(release(press(IDLE, 'ellipse', 'axial', [0, 0, 0], RED, flat).state, 'ellipse', 'coronal', [5, 0, 0]).save).toBeUndefined();
  });

  it('a point is saved on the press, a surface point only with its tool, and a release with nothing begun does nothing', () => {
    expect(press(IDLE, 'point', 'sagittal', [1, 1, 1], RED, flat).save).toEqual({ kind: 'point', points: [[1, 1, 1]], plane: null });
    expect(surface(IDLE, 'surface', [2, 2, 2]).save).toEqual({ kind: 'surface', points: [[2, 2, 2]], plane: null });
    expect(surface(IDLE, 'ruler', [2, 2, 2]).save).toBeUndefined();
    expect(release(IDLE, 'ruler', 'axial', [1, 1, 1])).toEqual({ state: IDLE });
  });
});

describe('the polygon', () => {
  const corners = (points: Vec3[], state: ToolState = IDLE) =>
    points.reduce((s, p) => press(s, 'polygon', 'axial', p, RED, flat).state, state);

  it('each click adds a corner; the draft is a line until the third corner makes it a polygon', () => {
    let out = press(IDLE, 'polygon', 'axial', [0, 0, 0], RED, flat);
    expect(out.status).toMatch(/^Polygon: 1 corner; click the first corner again or press Enter/);
    expect(out.state.draft).toMatchObject({
      kind: 'ruler',
      points: [
        [0, 0, 0],
        [0, 0, 0],
      ],
    });
    out = press(out.state, 'polygon', 'axial', [10, 0, 0], RED, flat);
    expect(out.status).toMatch(/^Polygon: 2 corners/);
    out = press(out.state, 'polygon', 'axial', [10, 10, 0], RED, flat);
    expect(out.state.draft).toMatchObject({ kind: 'polygon', plane: 'axial' });
    expect(release(out.state, 'polygon', 'axial', [10, 10, 0]).state).toBe(out.state);
  });

  it('a click within 8 pixels of the first corner closes it (from the third corner on), and saves the corners', () => {
    const three = corners([
      [0, 0, 0],
      [10, 0, 0],
      [10, 10, 0],
    ]);
    const out = press(three, 'polygon', 'axial', [0, 5.9, 0], RED, flat);
    expect(out.save).toEqual({
      kind: 'polygon',
      points: [
        [0, 0, 0],
        [10, 0, 0],
        [10, 10, 0],
      ],
      plane: 'axial',
    });
    expect(out.state.corners).toBeNull();
    expect(out.state.draft).toBeNull();
    const beyond = press(three, 'polygon', 'axial', [8.5, 0, 0], RED, flat);
    expect(beyond.save).toBeUndefined();
    expect(beyond.state.corners!.points).toHaveLength(4);
    // Not drawn on screen: no distance, so the click is a corner.
    expect(press(three, 'polygon', 'axial', [0, 0, 0], RED, offscreen).state.corners!.points).toHaveLength(4);
    // Two corners and a click on the first: a third corner, not a closing.
    expect(
      press(
        corners([
          [0, 0, 0],
          [10, 0, 0],
        ]),
        'polygon',
        'axial',
        [0, 0, 0],
        RED,
        flat,
      ).save,
    ).toBeUndefined();
  });

  it('Enter closes, refusing fewer than three corners; Escape drops it; a click on another plane starts again', () => {
    expect(
      closePolygon(
        corners([
          [0, 0, 0],
          [10, 0, 0],
          [0, 10, 0],
        ]),
      ).save?.kind,
    ).toBe('polygon');
    const two = closePolygon(
      corners([
        [0, 0, 0],
        [10, 0, 0],
      ]),
    );
    expect(two.save).toBeUndefined();
    expect(two.status).toBe('A polygon needs at least three corners.');
    expect(two.state.corners).toBeNull();
    const dropped = dropPolygon(
      corners([
        [0, 0, 0],
        [10, 0, 0],
        [0, 10, 0],
      ]),
    );
    expect(dropped).toEqual({ state: IDLE, status: 'Polygon dropped.' });
    const moved = press(
      corners([
        [0, 0, 0],
        [10, 0, 0],
      ]),
      'polygon',
      'coronal',
      [1, 2, 3],
      RED,
      flat,
    );
    expect(moved.state.corners).toEqual({ plane: 'coronal', points: [[1, 2, 3]] });
  });
});
