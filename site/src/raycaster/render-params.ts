import type { Vec3 } from '../../../contracts/montage';
import type { Clip, Lighting, Mode } from '../../../contracts/view-types';

export type { Clip, Lighting, Mode } from '../../../contracts/view-types';
export type Classification = 'preintegrated' | 'post';

/** Everything a frame depends on besides the volume, the tables and the camera. */
export interface RenderParams {
  mode: Mode;
  classification: Classification;
  /** Distance between samples, in voxels of the finest spacing (1 = one sample per voxel). */
  stepVoxels: number;
  /** Rays stop once their opacity passes this. */
  earlyTermination: number;
  /** Random ray starts against wood-grain artefacts; off for pixel tests. */
  jitter: boolean;
  lighting: Lighting;
  clip: Clip;
  /** For MIP, MinIP and average: the normalised values shown as black and white. */
  window: [number, number];
  emptySpaceSkipping: boolean;
}

export const DEFAULT_PARAMS: RenderParams = {
  mode: 'composite',
  classification: 'preintegrated',
  stepVoxels: 1,
  earlyTermination: 0.99,
  jitter: true,
  lighting: { enabled: true, ambient: 0.2, diffuse: 0.8, specular: 0.2, shininess: 20 },
  clip: { min: [0, 0, 0], max: [1, 1, 1], plane: null },
  window: [0, 1],
  emptySpaceSkipping: true,
};

/** Step length in mm for a volume's spacing. */
export function stepMm(params: Pick<RenderParams, 'stepVoxels'>, spacing: Vec3): number {
  return params.stepVoxels * Math.min(...spacing);
}

/** How long the shininess has held: its value and the full-quality frames in a row that used it. */
export interface ShininessRun {
  value: number;
  frames: number;
}

/**
 * Full-quality frames after which a whole shininess gets a program with it compiled in: a value
 * that is still changing (a slider being dragged) keeps pow rather than compiling one per step.
 */
export const SETTLE_FRAMES = 2;

/**
 * The run after one more frame with shininess `n`, and the exponent to compile into this frame's
 * program: `n` once a whole value from 1 to 1023 has held for more than SETTLE_FRAMES
 * full-quality frames, else 0 (pow with the uniform). Reduced-resolution frames neither count
 * nor get it.
 */
export function settleShininess(run: ShininessRun, n: number, fullQuality: boolean): { run: ShininessRun; whole: number } {
  if (!fullQuality) return { run, whole: 0 };
  const next = { value: n, frames: run.value === n ? run.frames + 1 : 1 };
  return { run: next, whole: next.frames > SETTLE_FRAMES && Number.isInteger(n) && n >= 1 && n < 1024 ? n : 0 };
}
