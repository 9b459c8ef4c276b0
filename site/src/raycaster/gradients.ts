import { allCodes, trilinear, trilinearCorners, type LoadedVolume, type VolumeData } from './volume-data';

/**
 * Precomputed gradients for lighting: per voxel, the central difference of the codes divided by
 * the spacing (so in physical space, anisotropic voxels respected), as RGBA bytes: the unit
 * direction in xyz (mapped from -1..1 to 0..255) and the magnitude relative to the volume's largest
 * in w. One trilinear fetch replaces six per lit sample; the CPU reference reads the same bytes.
 */
export function gradientBytes(volume: Pick<VolumeData, 'dims' | 'spacing' | 'codes'>): Uint8Array {
  const [nx, ny, nz] = volume.dims;
  const c = volume.codes;
  const plane = nx * ny;
  const [fx, fy, fz] = volume.spacing.map((s) => 1 / (2 * s)) as [number, number, number];
  const out = new Uint8Array(nx * ny * nz * 4);
  // Two passes, the first for the largest magnitude (w is relative to it), the second writing the
  // bytes: computing the differences twice is faster than keeping 12 bytes a voxel between them.
  // (Plain loops with no Math.hypot: this runs over every voxel when lighting is first used.)
  let largestSquared = 0;
  let inverseLargest = 0;
  for (let pass = 0; pass < 2; pass++) {
    let i = 0;
    for (let z = 0; z < nz; z++) {
      const zm = Math.max(0, z - 1) * plane;
      const zp = Math.min(nz - 1, z + 1) * plane;
      for (let y = 0; y < ny; y++) {
        const row = z * plane + y * nx;
        const ym = z * plane + Math.max(0, y - 1) * nx;
        const yp = z * plane + Math.min(ny - 1, y + 1) * nx;
        for (let x = 0; x < nx; x++, i++) {
          const gx = (c[row + Math.min(nx - 1, x + 1)]! - c[row + Math.max(0, x - 1)]!) * fx;
          const gy = (c[yp + x]! - c[ym + x]!) * fy;
          const gz = (c[zp + y * nx + x]! - c[zm + y * nx + x]!) * fz;
          const squared = gx * gx + gy * gy + gz * gz;
          if (pass === 0) {
            if (squared > largestSquared) largestSquared = squared;
            continue;
          }
          const length = Math.sqrt(squared);
          const half = length > 0 ? 0.5 / length : 0;
          // Values are within 0..255.5, so adding 0.5 and truncating rounds them.
          out[4 * i] = (gx * half + 0.5) * 255 + 0.5;
          out[4 * i + 1] = (gy * half + 0.5) * 255 + 0.5;
          out[4 * i + 2] = (gz * half + 0.5) * 255 + 0.5;
          out[4 * i + 3] = length * inverseLargest + 0.5;
        }
      }
    }
    inverseLargest = largestSquared > 0 ? 255 / Math.sqrt(largestSquared) : 0;
  }
  return out;
}

/** Trilinear sample of the gradient bytes at texture coordinates, as OpenGL filters RGBA8 (0..1). */
export function sampleGradient(bytes: Uint8Array, dims: [number, number, number], tx: number, ty: number, tz: number, out: number[]): void {
  const [nx, ny] = dims;
  const corners = trilinearCorners(dims, tx, ty, tz);
  for (let ch = 0; ch < 4; ch++) out[ch] = trilinear(corners, (x, y, z) => bytes[4 * (x + nx * (y + ny * z)) + ch]!) / 255;
}

/** A loaded volume's gradient bytes, made on first use and kept with it (a volume held in its textures reads its codes back for this once: a transient copy). */
export function volumeGradients(volume: LoadedVolume): Uint8Array {
  return (volume.gradients ??= gradientBytes({ ...volume, codes: allCodes(volume) }));
}
