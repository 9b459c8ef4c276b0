import { describe, expect, it } from 'vitest';
import {
  addPoint,
  describePoint,
  dragWindow,
  dragWindowLevel,
  fromCanvas,
  hexOf,
  hitTest,
  movePoint,
  niceTicks,
  nudge,
  recolour,
  removePoint,
  setPointNumbers,
  toCanvas,
  windowLevel,
} from '../../../site/src/viewer/tf-editor-model';
import { MAX_TF_POINTS } from '../../../contracts/view-state';

const domain = { min: -1000, max: 1000 };
const size = { width: 200, height: 100 };
const tf = [
  { value: -1000, r: 0, g: 0, b: 0, a: 0 },
  { value: 0, r: 1, g: 0, b: 0, a: 0.5 },
  { value: 1000, r: 1, g: 1, b: 1, a: 1 },
];

describe('transfer-function editor', () => {
  it('maps values to x and opacity to y (0 at the bottom), and back', () => {
    expect(toCanvas(tf[1]!, domain, size)).toEqual({ x: 100, y: 50 });
    expect(fromCanvas(150, 25, domain, size)).toEqual({ value: 500, a: 0.75 });
    expect(fromCanvas(-20, 500, domain, size)).toEqual({ value: -1000, a: 0 });
  });

  it('finds the point under the pointer within its radius', () => {
    expect(hitTest(tf, 103, 52, domain, size)).toBe(1);
    expect(hitTest(tf, 150, 52, domain, size)).toBe(-1);
  });

  it('adds a point with the colour already there, in value order', () => {
    const { tf: next, index } = addPoint(tf, 500, 0.2);
    expect(index).toBe(2);
    expect(next[2]).toEqual({ value: 500, r: 1, g: 0.5, b: 0.5, a: 0.2 });
  });

  it('stops adding points at the most a shared view can hold', () => {
    let many = tf;
    for (let i = 0; i < MAX_TF_POINTS; i++) many = addPoint(many, -999 + i, 0.1).tf;
    expect(many).toHaveLength(MAX_TF_POINTS);
    expect(addPoint(many, 10, 0.5)).toEqual({ tf: many, index: -1 });
  });

  it('moves points without letting them pass their neighbours or leave the ranges', () => {
    expect(movePoint(tf, 1, 2000, 3, domain)[1]).toMatchObject({ value: 1000, a: 1 });
    expect(movePoint(tf, 1, -5000, -1, domain)[1]).toMatchObject({ value: -1000, a: 0 });
    expect(nudge(tf, 1, 'ArrowRight', false, domain)![1]!.value).toBe(20);
    expect(nudge(tf, 1, 'ArrowUp', true, domain)![1]!.a).toBeCloseTo(0.6, 9);
    expect(nudge(tf, 1, 'x', false, domain)).toBeNull();
  });

  it('removes points but keeps two', () => {
    expect(removePoint(tf, 1)).toHaveLength(2);
    expect(removePoint(removePoint(tf, 1), 0)).toHaveLength(2);
  });

  it('recolours from a colour input and describes points for screen readers', () => {
    const next = recolour(tf, 1, '#336699');
    expect(hexOf(next[1]!)).toBe('#336699');
    expect(recolour(tf, 1, 'red')).toBe(tf);
    expect(describePoint(tf[1]!, 'HU', 1, 3)).toBe('point 2 of 3: value 0.0 HU, opacity 50 %');
  });
});

describe('window/level', () => {
  const ramp = [
    { value: -1000, r: 0, g: 0, b: 0, a: 0 },
    { value: 100, r: 1, g: 0, b: 0, a: 0 },
    { value: 300, r: 1, g: 1, b: 1, a: 0.8 },
    { value: 1000, r: 1, g: 1, b: 1, a: 0.8 },
  ];
  it('shifts and widens the interior about its centre, keeping the ends and the colours', () => {
    const shifted = windowLevel(ramp, 50, 1);
    expect(shifted.map((p) => p.value)).toEqual([-1000, 150, 350, 1000]);
    const wider = windowLevel(ramp, 0, 2);
    expect(wider.map((p) => p.value)).toEqual([-1000, 0, 400, 1000]);
    expect(wider.map((p) => [p.r, p.a])).toEqual(ramp.map((p) => [p.r, p.a]));
  });

  it('keeps the interior between the ends and in order', () => {
    const far = windowLevel(ramp, 5000, 1);
    expect(far.map((p) => p.value)).toEqual([-1000, 1000, 1000, 1000]);
    const narrow = windowLevel(ramp, 0, 0.01);
    expect(narrow[1]!.value).toBeLessThan(narrow[2]!.value);
  });

  it('moves both points of a two-point function, and a drag back restores it', () => {
    const two = [ramp[0]!, ramp[3]!];
    expect(windowLevel(two, 100, 0.5).map((p) => p.value)).toEqual([-400, 600]);
    const domain = { min: -1000, max: 1000 };
    expect(dragWindowLevel(ramp, 0, 0, domain)).toEqual(ramp);
    const down = dragWindowLevel(ramp, 0, 25, domain);
    expect(down[1]!.value).toBeCloseTo(200, 9);
    expect(dragWindowLevel(ramp, 100, 0, domain)[2]!.value - dragWindowLevel(ramp, 100, 0, domain)[1]!.value).toBeGreaterThan(200);
  });
});

describe('window drag (MIP, MinIP, average)', () => {
  it('widens to the right, raises the level downwards, stays inside 0..1 and never empties', () => {
    expect(dragWindow([0.2, 0.6], 0, 0)).toEqual([0.2, 0.6]);
    const wider = dragWindow([0.2, 0.6], 100, 0);
    expect(wider[1] - wider[0]).toBeCloseTo(0.4 * Math.exp(0.5), 9);
    expect((wider[0] + wider[1]) / 2).toBeCloseTo(0.4, 9);
    const up = dragWindow([0.2, 0.6], 0, 50);
    expect(up[0]).toBeCloseTo(0.3, 9);
    expect(up[1]).toBeCloseTo(0.7, 9);
    const top = dragWindow([0.2, 0.6], 0, 5000);
    expect(top[0]).toBeCloseTo(0.6, 12);
    expect(top[1]).toBeCloseTo(1, 12);
    expect(dragWindow([0.2, 0.6], 5000, 0)).toEqual([0, 1]);
    const narrow = dragWindow([0.2, 0.6], -5000, 0);
    expect(narrow[1] - narrow[0]).toBeCloseTo(1e-3, 12);
  });
});

describe('the editor’s value axis and typed numbers', () => {
  it('puts round ticks 1, 2 or 5 × 10^n apart over the domain', () => {
    expect(niceTicks(-1024, 3071, 4)).toEqual([-1000, 0, 1000, 2000, 3000]);
    expect(niceTicks(0, 1, 5)).toEqual([0, 0.2, 0.4, 0.6, 0.8, 1]);
    expect(niceTicks(13, 87, 3)).toEqual([20, 40, 60, 80]);
    expect(niceTicks(5, 5)).toEqual([5]);
  });

  it('moves the selected point to a typed value and opacity, within its neighbours', () => {
    const tf = [
      { value: 0, r: 0, g: 0, b: 0, a: 0 },
      { value: 50, r: 1, g: 0, b: 0, a: 0.5 },
      { value: 100, r: 1, g: 1, b: 1, a: 1 },
    ];
    const domain = { min: 0, max: 100 };
    expect(setPointNumbers(tf, 1, 70, 25, domain)[1]).toMatchObject({ value: 70, a: 0.25 });
    expect(setPointNumbers(tf, 1, 140, 250, domain)[1]).toMatchObject({ value: 100, a: 1 });
    expect(setPointNumbers(tf, 1, Number.NaN, 20, domain)).toBe(tf);
  });
});
