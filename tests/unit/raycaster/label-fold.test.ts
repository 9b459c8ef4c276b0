import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../../contracts/montage';
import { foldedTexel, labelFold } from '../../../site/src/raycaster/label-fold';

describe('a segmentation deeper than a 3D texture may be', () => {
  it('is not folded when it fits, and folded into the fewest slabs along y when it does not', () => {
    expect(labelFold([512, 512, 1024], 2048)).toEqual({ fold: 1, texture: [512, 512, 1024] });
    expect(labelFold([512, 512, 3000], 2048)).toEqual({ fold: 2, texture: [512, 1024, 1500] });
    expect(labelFold([40, 36, 64], 2048, 17)).toEqual({ fold: 4, texture: [40, 144, 16] });
    // No fold fits: too wide, or too many slabs for the height.
    expect(labelFold([4096, 16, 16], 2048)).toBeNull();
    expect(labelFold([512, 1500, 3000], 2048)).toBeNull();
  });

  it('keeps every voxel at its own offset (the codes upload as they are), inside the texture, one voxel a texel', () => {
    for (const [dims, side, depth] of [
      [[7, 5, 23], 64, 6],
      [[3, 4, 10], 10, 10],
      [[6, 2, 31], 64, 8],
    ] as Array<[Vec3, number, number]>) {
      const plan = labelFold(dims, side, depth)!;
      expect(plan.fold).toBeGreaterThanOrEqual(Math.ceil(dims[2] / depth));
      expect(plan.texture.every((n) => n <= side) && plan.texture[2] <= depth).toBe(true);
      const [tx, ty, tz] = plan.texture;
      const seen = new Set<number>();
      for (let z = 0; z < dims[2]; z++)
        for (let y = 0; y < dims[1]; y++)
          for (let x = 0; x < dims[0]; x++) {
            const [u, v, w] = foldedTexel([x, y, z], dims, plan.fold);
            expect(u < tx && v < ty && w < tz).toBe(true);
            const offset = u + tx * (v + ty * w);
            expect(offset).toBe(x + dims[0] * (y + dims[1] * z));
            seen.add(offset);
          }
      expect(seen.size).toBe(dims[0] * dims[1] * dims[2]);
    }
  });
});
