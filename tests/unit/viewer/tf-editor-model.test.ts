import { describe, expect, it } from 'vitest';
import { addPoint, describePoint, fromCanvas, hexOf, hitTest, movePoint, nudge, recolour, removePoint, toCanvas } from '../../../site/src/viewer/tf-editor-model';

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
