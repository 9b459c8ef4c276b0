import { describe, expect, it } from 'vitest';
import {
  codeAt,
  colourTable,
  displayOfView,
  layerView,
  formatMeanSd,
  formatMl,
  hexOf,
  initialDisplay,
  onlySegment,
  rgbOf,
  segmentReadout,
  view3dOf,
} from '../../../site/src/viewer/segmentation-model';

const segment = (value: number, name: string, colour: [number, number, number]) => ({
  value,
  name,
  colour,
  voxels: 10,
  volumeMl: 1,
  centroidRas: [0, 0, 0] as [number, number, number],
  box: null,
  mean: 1,
  sd: 0.5,
});
const manifest = { segments: [segment(3, 'Liver', [200, 100, 50]), segment(9, 'Spleen', [10, 20, 30])] };

describe('what the viewer shows of a segmentation', () => {
  it('starts with every segment shown in its own colour, half opaque, filled', () => {
    expect(initialDisplay(manifest)).toEqual({
      visible: [true, true],
      colours: [
        [200, 100, 50],
        [10, 20, 30],
      ],
      opacity: 0.5,
      outline: false,
    });
  });

  it('gives the GPU one RGBA entry per code, code 0 never drawn, hidden segments with alpha 0', () => {
    const d = onlySegment(initialDisplay(manifest), 1);
    expect(d.visible).toEqual([false, true]);
    expect([...colourTable(d)]).toEqual([0, 0, 0, 0, 200, 100, 50, 0, 10, 20, 30, 255]);
  });

  it('finds the code under a patient point, and none outside the volume', () => {
    const g = {
      dims: [2, 2, 1] as [number, number, number],
      spacing: [1, 1, 1] as [number, number, number],
      axes: [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
      ] as [[number, number, number], [number, number, number], [number, number, number]],
      origin: [0, 0, 0] as [number, number, number],
    };
    const codes = Uint8Array.from([0, 1, 2, 0]);
    expect(codeAt(g, codes, [1, 0, 0])).toBe(1);
    expect(codeAt(g, codes, [0.2, 0.9, 0])).toBe(2);
    expect(codeAt(g, codes, [5, 0, 0])).toBe(0);
    expect(segmentReadout(manifest, 2)).toBe('Spleen');
    expect(segmentReadout(manifest, 0)).toBe('');
  });

  it('words volumes and statistics for the legend, and round-trips colours through a colour input', () => {
    expect(formatMl(1234.567)).toBe('1,235 mL');
    expect(formatMl(12.345)).toBe('12.3 mL');
    expect(formatMl(0.0314)).toBe('0.03 mL');
    expect(formatMeanSd({ mean: 54.52, sd: 7.25 }, 'HU')).toBe('54.5 ± 7.25 HU');
    expect(formatMeanSd({ mean: null, sd: null }, 'HU')).toBe('');
    expect(hexOf([255, 8, 160])).toBe('#ff08a0');
    expect(rgbOf('#FF08a0')).toEqual([255, 8, 160]);
    expect(rgbOf('red')).toBeNull();
  });
});

describe('segments in the 3D view', () => {
  it('keeps the study faint, hides it, or shows the study alone', () => {
    expect(view3dOf('faint', { opacity: 0.4 })).toEqual({ opacity: 0.4, context: 0.15 });
    expect(view3dOf('only', { opacity: 0.4 })).toEqual({ opacity: 0.4, context: 0 });
    expect(view3dOf('off', { opacity: 0.4 })).toBeNull();
  });
});

describe('the layer in a view state', () => {
  it('keeps only what differs from the segmentation: hidden segments and changed colours by value', () => {
    const display = { ...onlySegment(initialDisplay(manifest), 1), opacity: 0.8, outline: true };
    display.colours[1] = [255, 255, 0];
    const view = layerView('seg-1', manifest, display, 'only');
    expect(view).toEqual({
      id: 'seg-1',
      opacity: 0.8,
      outline: true,
      in3d: 'only',
      hidden: [3],
      colours: [{ value: 9, colour: [255, 255, 0] }],
    });
    expect(displayOfView(manifest, view)).toEqual(display);
    expect(layerView('seg-1', manifest, initialDisplay(manifest), 'faint')).toMatchObject({ hidden: [], colours: [] });
  });

  it('passes over values the segmentation does not have (a view of another version of it)', () => {
    const display = displayOfView(manifest, {
      id: 'x',
      opacity: 0.2,
      outline: false,
      in3d: 'off',
      hidden: [4, 9],
      colours: [{ value: 5, colour: [1, 2, 3] }],
    });
    expect(display.visible).toEqual([true, false]);
    expect(display.colours).toEqual([
      [200, 100, 50],
      [10, 20, 30],
    ]);
  });
});
