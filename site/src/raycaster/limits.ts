import { boxFilter } from '../../../contracts/box-filter';
import type { Vec3 } from '../../../contracts/montage';

/** GPU memory a volume may take when the device says nothing of its own (volume and gradients together). */
export const DEFAULT_BUDGET_BYTES = 1024 * 1024 * 1024;
/** The budget's bounds, whatever the device reports or the user asks for. */
export const MIN_BUDGET_BYTES = 128 * 1024 * 1024;
export const MAX_BUDGET_BYTES = 8 * 1024 * 1024 * 1024;
/**
 * The largest single 3D texture tried first. Drivers refuse single allocations well below the
 * memory they have (a quarter of it is common); a texture that is refused all the same
 * (OUT_OF_MEMORY) is tried again in more, smaller slabs.
 */
export const DEFAULT_MAX_TEXTURE_BYTES = 512 * 1024 * 1024;
/** At most this many slab textures hold one volume (each takes a texture unit in both passes). */
export const MAX_SLABS = 4;

/** What the device allows a volume: its largest 3D texture side, a memory budget, the largest single texture. */
export interface GpuLimits {
  max3d: number;
  budgetBytes: number;
  maxTextureBytes: number;
  /**
   * Lighting gradients: 'texture' precomputes them (4 bytes a voxel, one fetch a lit sample),
   * 'shader' takes central differences of the codes at each lit sample (no memory). 'auto': the
   * texture when it fits the budget beside the volume, else the shader.
   */
  gradients: 'auto' | 'texture' | 'shader';
}

/** A run of slices held in one texture: `first` to `first + count - 1`. */
export interface Slab {
  first: number;
  count: number;
}

/** How a volume goes onto the GPU. */
export interface VolumePlan {
  /** 1: full resolution; else every side shrinks by this factor (box filter). */
  factor: number;
  /** The voxels held (the volume's own when factor is 1). */
  dims: Vec3;
  /** Slabs along z that share one slice at each border; one slab when the volume fits one texture. */
  slabs: Slab[];
  gradients: 'texture' | 'shader';
  /** GPU bytes of the codes and, when precomputed, the gradients. */
  bytes: number;
  /** Why it is reduced, in words (null at full resolution). */
  reason: string | null;
}

/**
 * A budget from what the device reports: a quarter of its memory (navigator.deviceMemory, which
 * browsers round and cap at 8 GiB), within MIN and MAX_BUDGET_BYTES; DEFAULT_BUDGET_BYTES when it
 * says nothing.
 */
export function defaultBudget(deviceMemoryGiB: number | undefined): number {
  if (!(deviceMemoryGiB !== undefined && deviceMemoryGiB > 0)) return DEFAULT_BUDGET_BYTES;
  return clampBudget((deviceMemoryGiB * 1024 * 1024 * 1024) / 4);
}

/** This device's budget: defaultBudget of what its browser reports (where there is a navigator: pages and workers). */
export function deviceBudget(): number {
  return defaultBudget(typeof navigator === 'undefined' ? undefined : (navigator as Navigator & { deviceMemory?: number }).deviceMemory);
}

export const clampBudget = (bytes: number): number => Math.min(MAX_BUDGET_BYTES, Math.max(MIN_BUDGET_BYTES, Math.round(bytes)));

/**
 * The fewest slabs along z (at most MAX_SLABS) whose every texture is within `max3d` slices and
 * `maxTextureBytes`, neighbours sharing their border slice; null when no such split exists.
 */
export function planSlabs(dims: Vec3, bytesPerVoxel: number, max3d: number, maxTextureBytes: number): Slab[] | null {
  const [nx, ny, nz] = dims;
  if (nx > max3d || ny > max3d) return null;
  for (let n = 1; n <= MAX_SLABS; n++) {
    // n slabs of `depth` slices overlapping by one cover nz slices when n * (depth - 1) + 1 >= nz.
    const depth = n === 1 ? nz : Math.ceil((nz - 1) / n) + 1;
    if (depth > max3d || nx * ny * depth * bytesPerVoxel > maxTextureBytes) continue;
    const slabs: Slab[] = [];
    for (let first = 0; slabs.length < n; first += depth - 1) slabs.push({ first, count: Math.min(depth, nz - first) });
    return slabs.filter((s) => s.count > 0);
  }
  return null;
}

/**
 * The plan for a volume: full resolution in as few slabs as the limits allow, with precomputed
 * gradients only where they fit; otherwise the smallest integer factor that fits.
 */
export function planVolume(dims: Vec3, sixteenBit: boolean, limits: GpuLimits): VolumePlan {
  const codeBytes = sixteenBit ? 2 : 1;
  for (let factor = 1; ; factor++) {
    const d = dims.map((n) => Math.ceil(n / factor)) as Vec3;
    const slabs = planSlabs(d, codeBytes, limits.max3d, limits.maxTextureBytes);
    if (!slabs) continue;
    const voxels = d[0] * d[1] * d[2];
    const bytes = slabs.reduce((sum, s) => sum + d[0] * d[1] * s.count, 0) * codeBytes;
    if (bytes > limits.budgetBytes && factor < Math.max(...dims)) continue;
    const gradientBytes = voxels * 4;
    const textureFits = slabs.length === 1 && gradientBytes <= limits.maxTextureBytes && bytes + gradientBytes <= limits.budgetBytes;
    const gradients = limits.gradients === 'auto' ? (textureFits ? 'texture' : 'shader') : limits.gradients;
    return {
      factor,
      dims: d,
      slabs,
      gradients,
      bytes: bytes + (gradients === 'texture' ? gradientBytes : 0),
      reason: factor === 1 ? null : reductionReason(dims, codeBytes, limits),
    };
  }
}

/** Why a volume cannot be held whole, in words. */
function reductionReason(dims: Vec3, codeBytes: number, limits: GpuLimits): string {
  if (dims[0] > limits.max3d || dims[1] > limits.max3d)
    return `a slice is wider than this device's largest 3D texture (${limits.max3d} voxels)`;
  if (!planSlabs(dims, codeBytes, limits.max3d, limits.maxTextureBytes))
    return `it needs more than ${MAX_SLABS} of this device's 3D textures`;
  return `the full volume needs ${formatBytes(dims[0] * dims[1] * dims[2] * codeBytes)} of graphics memory, over the budget of ${formatBytes(limits.budgetBytes)}`;
}

/** Bytes in binary units, as the budget control shows them. */
export function formatBytes(bytes: number): string {
  const units = ['bytes', 'KiB', 'MiB', 'GiB'];
  let value = bytes;
  let unit = 0;
  while (value >= 1024 && unit < units.length - 1) {
    value /= 1024;
    unit++;
  }
  return `${unit === 0 ? value : value.toFixed(value >= 10 ? 0 : 1)} ${units[unit]}`;
}

/** Box-filters codes by an integer factor along every axis (the mean of each f×f×f block). */
export function downsampleCodes(codes: Uint8Array | Uint16Array, dims: Vec3, f: number): { codes: Uint8Array | Uint16Array; dims: Vec3 } {
  return boxFilter((i) => codes[i]!, dims, f, codes instanceof Uint16Array);
}
