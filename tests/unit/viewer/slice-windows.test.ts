import { describe, expect, it } from 'vitest';
import {
  automaticWindow,
  CT_WINDOWS,
  dragSliceWindow,
  initialWindow,
  widthLevel,
  windowRange,
} from '../../../site/src/viewer/slice-windows';

describe('slice windows', () => {
  it('holds the standard CT windows as width and level in HU', () => {
    const byName = Object.fromEntries(CT_WINDOWS.map((w) => [w.name, w]));
    expect(Object.keys(byName)).toEqual(['Brain', 'Subdural', 'Stroke', 'Bone', 'Lung', 'Abdomen', 'Liver', 'Mediastinum']);
    expect(windowRange(byName['Brain']!)).toEqual([0, 80]);
    expect(windowRange(byName['Lung']!)).toEqual([-1350, 150]);
    expect(widthLevel([-160, 240])).toEqual({ width: 400, level: 40 });
  });

  it('opens CT in HU on a soft-tissue window and anything else on the histogram', () => {
    const histogram = { min: 0, max: 1000, counts: [900, 50, 10, 20, 40, 60, 50, 30, 10, 5] };
    expect(initialWindow({ modality: 'CT', value: { unit: 'HU' }, histogram })).toEqual([-150, 250]);
    const mr = initialWindow({ modality: 'MR', value: { unit: '' }, histogram });
    // The background peak in the first bins is left out; the top reaches the 99.5th percentile.
    expect(mr[0]).toBeGreaterThanOrEqual(100);
    expect(mr[1]).toBeGreaterThan(800);
    expect(mr[1]).toBeLessThanOrEqual(1000);
  });

  it('copes with an empty or flat histogram', () => {
    expect(automaticWindow({ min: 5, max: 5, counts: [10] })).toEqual([5, 6]);
    const w = automaticWindow({ min: 0, max: 100, counts: [0, 0, 0, 0] });
    expect(w[1]).toBeGreaterThan(w[0]);
  });

  it('right-drag: right widens, up raises the level', () => {
    const start: [number, number] = [-160, 240];
    const wider = widthLevel(dragSliceWindow(start, 50, 0, 4000));
    expect(wider.width).toBeGreaterThan(400);
    expect(wider.level).toBeCloseTo(40, 9);
    const higher = widthLevel(dragSliceWindow(start, 0, -50, 4000));
    expect(higher.level).toBeGreaterThan(40);
    expect(widthLevel(dragSliceWindow(start, -10000, 0, 4000)).width).toBeGreaterThan(0);
  });
});
