import { describe, expect, it } from 'vitest';
import { anteriorMip } from '../../../converter/thumbnail';

describe('thumbnail', () => {
  it('shows the anterior view: superior up, the patient’s right on the left, the brightest along y', () => {
    const dims: [number, number, number] = [4, 3, 2];
    const codes = new Uint8Array(4 * 3 * 2);
    // A bright voxel at the patient's far right (largest x), superior slice, behind a dim one.
    codes[3 + 4 * (2 + 3 * 1)] = 200;
    codes[3 + 4 * (0 + 3 * 1)] = 50;
    codes[0] = 100;
    const t = anteriorMip(codes, dims, [1, 1, 1], 4);
    expect([t.width, t.height]).toEqual([4, 2]);
    // Top-left: superior, patient's right: the MIP (200) is the brightest.
    expect(t.pixels[0]).toBe(255);
    // Bottom-right: inferior, patient's left (x = 0): 100 of 200.
    expect(t.pixels[1 * 4 + 3]).toBeGreaterThan(100);
    expect(t.pixels[1 * 4 + 3]).toBeLessThan(255);
    expect(t.pixels[1 * 4 + 0]).toBe(0);
  });

  it('keeps the physical aspect ratio and reads offset 16-bit codes', () => {
    const dims: [number, number, number] = [10, 10, 5];
    const data = new Int16Array(500).map((_, i) => (i % 10) - 1000);
    const t = anteriorMip({ data, offset: 1000 }, dims, [1, 1, 4], 160);
    // 10 mm wide, 20 mm tall.
    expect([t.width, t.height]).toEqual([80, 160]);
    expect(t.pixels[0]).toBe(255);
    expect(t.pixels[79]).toBe(0);
  });
});
