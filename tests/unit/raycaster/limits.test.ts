import { describe, expect, it } from 'vitest';
import {
  defaultBudget,
  downsampleCodes,
  MAX_BUDGET_BYTES,
  MIN_BUDGET_BYTES,
  planSlabs,
  planVolume,
  type GpuLimits,
} from '../../../site/src/raycaster/limits';

const GiB = 1024 ** 3;
const MiB = 1024 ** 2;
const device: GpuLimits = { max3d: 2048, budgetBytes: GiB, maxTextureBytes: 512 * MiB, gradients: 'auto' };

describe('planning a volume onto the GPU', () => {
  it('keeps a thin-slice CT at full resolution: 2 bytes a voxel, gradients taken in the shader when their texture does not fit', () => {
    const plan = planVolume([512, 512, 1024], true, device);
    expect(plan.factor).toBe(1);
    expect(plan.slabs).toEqual([{ first: 0, count: 1024 }]);
    expect(plan.gradients).toBe('shader');
    expect(plan.bytes).toBe(512 * 512 * 1024 * 2);
    expect(plan.reason).toBeNull();
  });

  it('precomputes the gradients where they fit beside the volume', () => {
    const plan = planVolume([256, 256, 256], true, device);
    expect(plan).toMatchObject({ factor: 1, gradients: 'texture', bytes: 256 ** 3 * 6 });
    expect(planVolume([256, 256, 256], true, { ...device, gradients: 'shader' })).toMatchObject({
      gradients: 'shader',
      bytes: 256 ** 3 * 2,
    });
  });

  it('splits a volume larger than one texture into slabs that share their border slice', () => {
    const plan = planVolume([512, 512, 2048], true, { ...device, budgetBytes: 2 * GiB, maxTextureBytes: 600 * MiB });
    expect(plan.factor).toBe(1);
    expect(plan.slabs).toEqual([
      { first: 0, count: 1025 },
      { first: 1024, count: 1024 },
    ]);
    // 1025 slices are just over 512 MiB: three slabs then.
    expect(planVolume([512, 512, 2048], true, { ...device, budgetBytes: 2 * GiB }).slabs.map((s) => s.count)).toEqual([684, 684, 682]);
    // Deeper than the largest 3D texture: slabs too, each within it.
    const deep = planSlabs([64, 64, 5000], 1, 2048, Infinity)!;
    expect(deep.length).toBe(3);
    expect(deep.every((s) => s.count <= 2048)).toBe(true);
    expect(deep[deep.length - 1]!.first + deep[deep.length - 1]!.count).toBe(5000);
    for (let i = 1; i < deep.length; i++) expect(deep[i]!.first).toBe(deep[i - 1]!.first + deep[i - 1]!.count - 1);
  });

  it('reduces only what the limits force, and says why', () => {
    const wide = planVolume([3000, 400, 400], false, device);
    expect(wide.factor).toBe(2);
    expect(wide.reason).toMatch(/wider than this device's largest 3D texture \(2048/);
    const budget = planVolume([512, 512, 2048], true, { ...device, budgetBytes: 512 * MiB });
    expect(budget.factor).toBe(2);
    expect(budget.dims).toEqual([256, 256, 1024]);
    expect(budget.reason).toMatch(/needs 1\.0 GiB of graphics memory, over the budget of 512 MiB/);
    // More slabs than allowed: reduced instead.
    expect(planVolume([64, 64, 9000], false, { ...device, max3d: 2048 }).factor).toBe(2);
  });

  it('sizes the budget from the memory the device reports, within bounds', () => {
    expect(defaultBudget(undefined)).toBe(GiB);
    expect(defaultBudget(8)).toBe(2 * GiB);
    expect(defaultBudget(0.25)).toBe(MIN_BUDGET_BYTES);
    expect(defaultBudget(1024)).toBe(MAX_BUDGET_BYTES);
  });

  it('averages each block, including the partial ones at the far edges', () => {
    const codes = Uint8Array.from([0, 10, 20, 30, 40]);
    expect(Array.from(downsampleCodes(codes, [5, 1, 1], 2).codes)).toEqual([5, 25, 40]);
    // In three dimensions: a 3×3×3 volume by 2 gives 2×2×2, the corner block the mean of 8 voxels.
    const cube = Uint16Array.from({ length: 27 }, (_, i) => i * 100);
    const small = downsampleCodes(cube, [3, 3, 3], 2);
    expect(small.dims).toEqual([2, 2, 2]);
    expect(small.codes[0]).toBe(Math.round(([0, 1, 3, 4, 9, 10, 12, 13].reduce((a, b) => a + b, 0) * 100) / 8));
    expect(small.codes[7]).toBe(2600);
  });
});
