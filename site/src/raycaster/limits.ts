import type { Vec3 } from '../../../contracts/montage';

/** GPU memory a volume may take by default (volume and gradient textures together). */
export const DEFAULT_BUDGET_BYTES = 1024 * 1024 * 1024;

/** Bytes per voxel on the GPU: the volume (1 or 2) and the lighting gradients (4). */
export function gpuBytesPerVoxel(sixteenBit: boolean): number {
  return (sixteenBit ? 2 : 1) + 4;
}

/**
 * The smallest integer factor by which every side must shrink so the volume fits the GPU's
 * largest 3D texture and the memory budget. 1 means it fits as it is.
 */
export function downsampleFactor(dims: Vec3, sixteenBit: boolean, max3d: number, budgetBytes = DEFAULT_BUDGET_BYTES): number {
  for (let f = 1; ; f++) {
    const d = dims.map((n) => Math.ceil(n / f));
    const bytes = d[0]! * d[1]! * d[2]! * gpuBytesPerVoxel(sixteenBit);
    if (d.every((n) => n <= max3d) && bytes <= budgetBytes) return f;
  }
}

/** Box-filters codes by an integer factor along every axis (the mean of each f×f×f block). */
export function downsampleCodes(codes: Uint8Array | Uint16Array, dims: Vec3, f: number): { codes: Uint8Array | Uint16Array; dims: Vec3 } {
  const [nx, ny, nz] = dims;
  const out: Vec3 = [Math.ceil(nx / f), Math.ceil(ny / f), Math.ceil(nz / f)];
  const result = codes instanceof Uint16Array ? new Uint16Array(out[0] * out[1] * out[2]) : new Uint8Array(out[0] * out[1] * out[2]);
  let o = 0;
  for (let z = 0; z < out[2]; z++)
    for (let y = 0; y < out[1]; y++)
      for (let x = 0; x < out[0]; x++, o++) {
        let sum = 0;
        let count = 0;
        for (let k = z * f; k < Math.min(nz, (z + 1) * f); k++)
          for (let j = y * f; j < Math.min(ny, (y + 1) * f); j++)
            for (let i = x * f; i < Math.min(nx, (x + 1) * f); i++) {
              sum += codes[i + nx * (j + ny * k)]!;
              count++;
            }
        result[o] = Math.round(sum / count);
      }
  return { codes: result, dims: out };
}
