import type { Vec3 } from '../contracts/montage';
import type { Codes } from './quantize';

/** A small grey picture of a study for the dataset list. */
export interface Thumbnail {
  width: number;
  height: number;
  /** Row-major grey values, top row first. */
  pixels: Uint8Array;
}

export const THUMBNAIL_SIDE = 160;

export const codeAt = (codes: Codes): ((i: number) => number) =>
  ArrayBuffer.isView(codes) ? (i) => codes[i]! : (i) => codes.data[i]! - codes.offset;

/**
 * The anterior maximum-intensity projection of RAS+ codes: as when facing the patient, superior at
 * the top and the patient's right on the left; at the physical aspect ratio, the longer side
 * `side` pixels; grey levels stretched between the 0.5th and 99.5th percentiles of the projection.
 */
export function anteriorMip(codes: Codes, dims: Vec3, spacing: Vec3, side = THUMBNAIL_SIDE): Thumbnail {
  const [nx, ny, nz] = dims;
  const at = codeAt(codes);
  const mip = new Float64Array(nx * nz);
  for (let z = 0; z < nz; z++) {
    for (let x = 0; x < nx; x++) {
      let best = -Infinity;
      for (let y = 0; y < ny; y++) best = Math.max(best, at(x + nx * (y + ny * z)));
      mip[x + nx * z] = best;
    }
  }
  const sorted = Float64Array.from(mip).sort();
  const lo = sorted[Math.floor(0.005 * (sorted.length - 1))]!;
  const hi = sorted[Math.ceil(0.995 * (sorted.length - 1))]!;
  const widthMm = nx * spacing[0];
  const heightMm = nz * spacing[2];
  const scale = side / Math.max(widthMm, heightMm);
  const width = Math.max(1, Math.round(widthMm * scale));
  const height = Math.max(1, Math.round(heightMm * scale));
  const pixels = new Uint8Array(width * height);
  for (let row = 0; row < height; row++) {
    // Top row is the most superior slice.
    const z = Math.min(nz - 1, Math.floor(((height - 1 - row + 0.5) / height) * nz));
    for (let col = 0; col < width; col++) {
      // The left column is the patient's right: the largest x.
      const x = Math.min(nx - 1, Math.floor(((width - 1 - col + 0.5) / width) * nx));
      const v = mip[x + nx * z]!;
      pixels[row * width + col] = hi > lo ? Math.round(Math.min(1, Math.max(0, (v - lo) / (hi - lo))) * 255) : v > 0 ? 255 : 0;
    }
  }
  return { width, height, pixels };
}
