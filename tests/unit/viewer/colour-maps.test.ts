import { describe, expect, it } from 'vitest';
import { evaluate } from '../../../site/src/raycaster/transfer-function';
import { applyColourMap, colourAt, COLOUR_MAPS } from '../../../site/src/viewer/colour-maps';
import { MAX_TF_POINTS } from '../../../contracts/view-state';

const map = (name: string) => COLOUR_MAPS.find((m) => m.name === name)!;
const tf = [
  { value: -1000, r: 0.5, g: 0.5, b: 0.5, a: 0 },
  { value: 100, r: 0.5, g: 0.5, b: 0.5, a: 0 },
  { value: 500, r: 0.5, g: 0.5, b: 0.5, a: 0.6 },
  { value: 3000, r: 0.5, g: 0.5, b: 0.5, a: 0.6 },
];

describe('colour maps', () => {
  it('every map runs from t = 0 to t = 1 in order, with colours in 0..1', () => {
    for (const m of COLOUR_MAPS) {
      expect(m.stops[0]![0]).toBe(0);
      expect(m.stops[m.stops.length - 1]![0]).toBe(1);
      m.stops.forEach(([t], i) => i > 0 && expect(t).toBeGreaterThan(m.stops[i - 1]![0]));
      for (const [, ...c] of m.stops) for (const x of c) expect(x).toBeGreaterThanOrEqual(0), expect(x).toBeLessThanOrEqual(1);
    }
    expect(colourAt(map('Grey'), 0.25)).toEqual([0.25, 0.25, 0.25]);
    expect(colourAt(map('Hot'), 2)).toEqual([1, 1, 1]);
  });

  it('recolours across the working span and keeps the opacity curve exactly', () => {
    const grey = applyColourMap(tf, map('Grey'));
    expect(grey.find((p) => p.value === 100)).toMatchObject({ r: 0, g: 0, b: 0 });
    expect(grey.find((p) => p.value === 500)).toMatchObject({ r: 1, g: 1, b: 1 });
    expect(grey.find((p) => p.value === 3000)).toMatchObject({ r: 1, g: 1, b: 1 });
    for (const v of [-1000, 0, 100, 250, 300, 499, 500, 2000, 3000]) expect(evaluate(grey, v)[3]).toBeCloseTo(evaluate(tf, v)[3], 12);
    const warm = applyColourMap(tf, map('Cool-warm'));
    // The map's stops became points (its mid grey sits in the middle of the span).
    expect(warm.length).toBe(tf.length + 3);
    expect(warm.find((p) => p.value === 300)).toMatchObject({ r: 0.865, g: 0.865, b: 0.865 });
  });

  it('never grows past what a shared view can hold', () => {
    const many = Array.from({ length: MAX_TF_POINTS - 1 }, (_, i) => ({ value: i * i, r: 0, g: 0, b: 0, a: i / 100 }));
    expect(applyColourMap(many, map('Viridis')).length).toBe(MAX_TF_POINTS);
  });
});
