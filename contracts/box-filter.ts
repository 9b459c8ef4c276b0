import type { Vec3 } from './montage';

/**
 * Box-filters a volume by an integer factor along every axis: each output voxel is the rounded
 * mean of its f×f×f block (partial blocks at the far edges average what they have). The montage's
 * coarse level is made this way by the converter, and a renderer shrinks a volume too large for
 * its device the same way. `at(i)` reads input voxel i (x fastest).
 */
export function boxFilter(
  at: (i: number) => number,
  dims: Vec3,
  f: number,
  sixteenBit: boolean,
): { codes: Uint8Array | Uint16Array; dims: Vec3 } {
  if (!(Number.isInteger(f) && f >= 1)) throw new RangeError('the factor must be a positive integer');
  const [nx, ny, nz] = dims;
  const out: Vec3 = [Math.ceil(nx / f), Math.ceil(ny / f), Math.ceil(nz / f)];
  const [ox, oy] = out;
  // Sums of one output slice at a time: memory of a slice, not of the volume.
  const sums = new Float64Array(ox * oy);
  const result = sixteenBit ? new Uint16Array(ox * oy * out[2]) : new Uint8Array(ox * oy * out[2]);
  const blockX = (x: number) => Math.min(f, nx - x * f);
  const blockY = (y: number) => Math.min(f, ny - y * f);
  for (let z0 = 0; z0 < out[2]; z0++) {
    sums.fill(0);
    const depth = Math.min(f, nz - z0 * f);
    for (let k = z0 * f; k < z0 * f + depth; k++)
      for (let j = 0; j < ny; j++) {
        const row = ((j / f) | 0) * ox;
        const base = nx * (j + ny * k);
        for (let i = 0; i < nx; i++) sums[row + ((i / f) | 0)]! += at(base + i);
      }
    const slice = z0 * ox * oy;
    for (let y = 0; y < oy; y++)
      for (let x = 0; x < ox; x++) result[slice + x + ox * y] = Math.round(sums[x + ox * y]! / (blockX(x) * blockY(y) * depth));
  }
  return { codes: result, dims: out };
}
