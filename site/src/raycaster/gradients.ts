import { trilinear, trilinearCorners, type VolumeData } from './volume-data';

/**
 * Precomputed gradients for lighting: per voxel, the central difference of the codes divided by
 * the spacing (so in physical space, anisotropic voxels respected), as RGBA bytes: the unit
 * direction in xyz (mapped from -1..1 to 0..255) and the magnitude relative to the volume's largest
 * in w. One trilinear fetch replaces six per lit sample; the CPU reference reads the same bytes.
 */
export function gradientBytes(volume: Pick<VolumeData, 'dims' | 'spacing' | 'codes'>): Uint8Array {
  const [nx, ny, nz] = volume.dims;
  const [sx, sy, sz] = volume.spacing;
  const c = volume.codes;
  const n = nx * ny * nz;
  const raw = new Float32Array(n * 3);
  let largest = 0;
  let i = 0;
  for (let z = 0; z < nz; z++) {
    const zm = Math.max(0, z - 1) * nx * ny;
    const zp = Math.min(nz - 1, z + 1) * nx * ny;
    for (let y = 0; y < ny; y++) {
      const ym = Math.max(0, y - 1) * nx;
      const yp = Math.min(ny - 1, y + 1) * nx;
      for (let x = 0; x < nx; x++, i++) {
        const row = z * nx * ny + y * nx;
        const gx = (c[row + Math.min(nx - 1, x + 1)]! - c[row + Math.max(0, x - 1)]!) / (2 * sx);
        const gy = (c[z * nx * ny + yp + x]! - c[z * nx * ny + ym + x]!) / (2 * sy);
        const gz = (c[zp + y * nx + x]! - c[zm + y * nx + x]!) / (2 * sz);
        raw[3 * i] = gx;
        raw[3 * i + 1] = gy;
        raw[3 * i + 2] = gz;
        largest = Math.max(largest, Math.hypot(gx, gy, gz));
      }
    }
  }
  const out = new Uint8Array(n * 4);
  for (let v = 0; v < n; v++) {
    const gx = raw[3 * v]!;
    const gy = raw[3 * v + 1]!;
    const gz = raw[3 * v + 2]!;
    const length = Math.hypot(gx, gy, gz);
    const inv = length > 0 ? 1 / length : 0;
    out[4 * v] = Math.round((gx * inv * 0.5 + 0.5) * 255);
    out[4 * v + 1] = Math.round((gy * inv * 0.5 + 0.5) * 255);
    out[4 * v + 2] = Math.round((gz * inv * 0.5 + 0.5) * 255);
    out[4 * v + 3] = largest > 0 ? Math.round((length / largest) * 255) : 0;
  }
  return out;
}

/** Trilinear sample of the gradient bytes at texture coordinates, as OpenGL filters RGBA8 (0..1). */
export function sampleGradient(bytes: Uint8Array, dims: [number, number, number], tx: number, ty: number, tz: number, out: number[]): void {
  const [nx, ny] = dims;
  const corners = trilinearCorners(dims, tx, ty, tz);
  for (let ch = 0; ch < 4; ch++) out[ch] = trilinear(corners, (x, y, z) => bytes[4 * (x + nx * (y + ny * z)) + ch]!) / 255;
}
