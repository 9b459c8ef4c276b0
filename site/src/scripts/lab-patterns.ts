import type { Vec3 } from '../../../contracts/montage';

/**
 * Synthetic test volumes for the renderer's lab page, as functions of voxel coordinates returning
 * a value in 0..1: smooth, asymmetric (so orientation mistakes show), with empty space around.
 */
export const PATTERNS: Record<string, (x: number, y: number, z: number, dims: Vec3) => number> = {
  // A soft shell with a denser off-centre ball: opaque and transparent parts, and gradients for lighting.
  shell(x, y, z, [nx, ny, nz]) {
    const u = (2 * (x + 0.5)) / nx - 1;
    const v = (2 * (y + 0.5)) / ny - 1;
    const w = (2 * (z + 0.5)) / nz - 1;
    const r = Math.hypot(u, v, w);
    const shell = Math.exp(-(((r - 0.6) / 0.12) ** 2));
    const ball = Math.exp(-((Math.hypot(u - 0.35, v + 0.2, w - 0.25) / 0.18) ** 2));
    return Math.min(1, 0.55 * shell + 0.9 * ball);
  },
  // Broad blobs: smooth at the voxel scale, so a sharp TF is the only high frequency (the case
  // pre-integration is for).
  smooth(x, y, z, [nx, ny, nz]) {
    const u = (2 * (x + 0.5)) / nx - 1;
    const v = (2 * (y + 0.5)) / ny - 1;
    const w = (2 * (z + 0.5)) / nz - 1;
    return 0.8 * Math.exp(-(u * u + v * v + w * w) / 0.35) + 0.25 * Math.exp(-((u - 0.4) ** 2 + (v + 0.3) ** 2 + w * w) / 0.08);
  },
  // A linear ramp along x times a smooth bump: every value appears, MIP and MinIP differ per ray.
  ramp(x, y, z, [nx, ny, nz]) {
    const bump = Math.exp(-((((2 * (y + 0.5)) / ny - 1) ** 2 + ((2 * (z + 0.5)) / nz - 1) ** 2) / 0.5));
    return ((x + 0.5) / nx) * bump;
  },
};
