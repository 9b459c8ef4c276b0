import { describe, expect, it } from 'vitest';
import { dicomLabToRgb, labToRgb, paletteColour } from '../../../../converter/labels/colours';

describe('segment colours', () => {
  it('converts CIELab (D65) to sRGB at known points', () => {
    expect(labToRgb(100, 0, 0)).toEqual([255, 255, 255]);
    expect(labToRgb(0, 0, 0)).toEqual([0, 0, 0]);
    // sRGB red, green and blue in L*a*b* (D65).
    expect(labToRgb(53.2408, 80.0925, 67.2032)).toEqual([255, 0, 0]);
    expect(labToRgb(87.7347, -86.1827, 83.1793)).toEqual([0, 255, 0]);
    expect(labToRgb(32.297, 79.1875, -107.8602)).toEqual([0, 0, 255]);
    const grey = labToRgb(53.585, 0, 0);
    expect(grey.every((v) => Math.abs(v - 128) <= 1)).toBe(true);
  });

  it("reads DICOM's scaled CIELab triplets", () => {
    const scaled = (l: number, a: number, b: number) => [
      Math.round((l * 65535) / 100),
      Math.round(((a + 128) * 65535) / 255),
      Math.round(((b + 128) * 65535) / 255),
    ];
    expect(dicomLabToRgb(scaled(53.2408, 80.0925, 67.2032))).toEqual([255, 0, 0]);
    expect(dicomLabToRgb([65535, 32896, 32896])).toEqual([255, 255, 255]);
  });

  it('gives neighbouring segments clearly different default colours', () => {
    const colours = Array.from({ length: 40 }, (_, k) => paletteColour(k));
    for (let k = 1; k < colours.length; k++) {
      const d = Math.hypot(...colours[k]!.map((v, c) => v - colours[k - 1]![c]!));
      expect(d, `colours ${k - 1} and ${k}`).toBeGreaterThan(60);
    }
    expect(new Set(colours.map((c) => c.join())).size).toBe(40);
  });
});
