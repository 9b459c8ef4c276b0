import type { TransferFunction } from '../../../contracts/view-types';

export type { ControlPoint, TransferFunction } from '../../../contracts/view-types';

/** How normalised sample values s ∈ [0, 1] (a texture fetch) map to physical values. */
export interface ValueDomain {
  /** Physical value at s = 0 and at s = 1. */
  min: number;
  max: number;
}

/** Entries of every lookup table over s. Entry i stands for s = i / (TABLE_SIZE - 1). */
export const TABLE_SIZE = 256;

/** The physical value of table entry i. */
export function entryValue(domain: ValueDomain, i: number, n = TABLE_SIZE): number {
  return domain.min + ((domain.max - domain.min) * i) / (n - 1);
}

/** Linear interpolation of the points at a physical value. */
export function evaluate(tf: TransferFunction, value: number): [number, number, number, number] {
  if (tf.length === 0) return [0, 0, 0, 0];
  const first = tf[0]!;
  const last = tf[tf.length - 1]!;
  if (value <= first.value) return [first.r, first.g, first.b, first.a];
  if (value >= last.value) return [last.r, last.g, last.b, last.a];
  let i = 1;
  while (tf[i]!.value < value) i++;
  const p = tf[i - 1]!;
  const q = tf[i]!;
  const f = q.value > p.value ? (value - p.value) / (q.value - p.value) : 1;
  return [p.r + (q.r - p.r) * f, p.g + (q.g - p.g) * f, p.b + (q.b - p.b) * f, p.a + (q.a - p.a) * f];
}

/** Sorts points by value and checks them; throws on NaN or components outside 0..1. */
export function normalise(tf: TransferFunction): TransferFunction {
  for (const p of tf) {
    if (![p.value, p.r, p.g, p.b, p.a].every(Number.isFinite)) throw new Error('transfer function point with a non-finite number');
    if ([p.r, p.g, p.b, p.a].some((c) => c < 0 || c > 1)) throw new Error('transfer function colour and opacity must be within 0..1');
  }
  return [...tf].sort((a, b) => a.value - b.value);
}

/** The TF sampled at every table entry: RGBA floats, opacity per one-voxel step. */
export function sampleTable(tf: TransferFunction, domain: ValueDomain, n = TABLE_SIZE): Float32Array {
  const sorted = normalise(tf);
  const out = new Float32Array(n * 4);
  for (let i = 0; i < n; i++) out.set(evaluate(sorted, entryValue(domain, i, n)), 4 * i);
  return out;
}

/** A grey ramp from transparent black at `lo` to opaque white at `hi` (physical units). */
export function greyRamp(lo: number, hi: number, maxOpacity = 1): TransferFunction {
  return [
    { value: lo, r: 0, g: 0, b: 0, a: 0 },
    { value: hi, r: 1, g: 1, b: 1, a: maxOpacity },
  ];
}
