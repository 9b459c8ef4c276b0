import { describe, expect, it } from 'vitest';
import { downsampleCodes, downsampleFactor } from '../../../site/src/raycaster/limits';

describe('fitting a volume to the GPU', () => {
  it('keeps volumes that fit and shrinks the others by the smallest factor', () => {
    expect(downsampleFactor([256, 256, 256], true, 2048)).toBe(1);
    expect(downsampleFactor([3000, 400, 400], false, 2048)).toBe(2);
    // 512³ × 6 bytes is 805 MB: over a 512 MB budget, so every side halves.
    expect(downsampleFactor([512, 512, 512], true, 2048, 512 * 1024 * 1024)).toBe(2);
  });

  it('averages each block, including the partial ones at the far edges', () => {
    const codes = Uint8Array.from([0, 10, 20, 30, 40]);
    expect(Array.from(downsampleCodes(codes, [5, 1, 1], 2).codes)).toEqual([5, 25, 40]);
  });
});
