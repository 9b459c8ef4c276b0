import { describe, expect, it } from 'vitest';
import { gradientBytes, sampleGradient } from '../../../site/src/raycaster/gradients';
import { syntheticVolume } from '../../../site/src/raycaster/volume-data';

const decode = (bytes: Uint8Array, v: number) => [0, 1, 2].map((ch) => (bytes[4 * v + ch]! / 255) * 2 - 1);

describe('precomputed gradients', () => {
  it('point up the ramp, as unit vectors with their relative magnitude', () => {
    const volume = syntheticVolume([6, 6, 6], [1, 1, 1], 255, (x) => x * 40);
    const bytes = gradientBytes(volume);
    const centre = 3 + 6 * (3 + 6 * 3);
    const [gx, gy, gz] = decode(bytes, centre);
    expect(gx).toBeCloseTo(1, 2);
    expect(Math.abs(gy!)).toBeLessThan(0.01);
    expect(Math.abs(gz!)).toBeLessThan(0.01);
    expect(bytes[4 * centre + 3]).toBe(255);
  });

  it('are taken in physical space: a coarse axis weighs less', () => {
    // The same code step along x and along z, but z voxels are 4 times thicker.
    const volume = syntheticVolume([6, 6, 6], [1, 1, 4], 255, (x, _y, z) => x * 20 + z * 20);
    const [gx, , gz] = decode(gradientBytes(volume), 3 + 6 * (3 + 6 * 3));
    expect(gx! / gz!).toBeCloseTo(4, 1);
  });

  it('are sampled trilinearly like the GPU samples an RGBA8 texture', () => {
    const volume = syntheticVolume([4, 1, 1], [1, 1, 1], 255, (x) => x * x * 10);
    const bytes = gradientBytes(volume);
    const out = [0, 0, 0, 0];
    sampleGradient(bytes, [4, 1, 1], 0.5, 0.5, 0.5, out);
    expect(out[3]).toBeCloseTo((bytes[4 * 1 + 3]! + bytes[4 * 2 + 3]!) / 2 / 255, 6);
  });
});
