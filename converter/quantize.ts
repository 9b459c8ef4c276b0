import type { Encoding, Histogram, ValueMapping } from '../contracts/montage';
import { InputError } from './errors';
import { storedRange, type Volume, type VoxelArray } from './volume';

export const HISTOGRAM_BINS = 256;

/**
 * One code per voxel (bytes for gray8, 0..65535 for gray16): an array, or for exact 16-bit pages
 * the voxels themselves minus an offset, read as the rows are written (one volume-sized copy less).
 */
export type Codes = Uint8Array | Uint16Array | { data: VoxelArray; offset: number };

/** The page codes of a volume and how they map back to physical values. */
export interface Encoded {
  encoding: Encoding;
  codes: Codes;
  /** physical = code × slope + intercept, for every code. */
  value: ValueMapping;
  histogram: Histogram;
  notes: string[];
}

export interface EncodeOptions {
  bits?: 8 | 16;
  /** Physical window for 8-bit pages. */
  window?: [number, number];
}

const isIntegerData = (volume: Volume) => !(volume.data instanceof Float32Array || volume.data instanceof Float64Array);

/** A 256-bin histogram of physical values over [min, max]. */
export function physicalHistogram(volume: Volume, min: number, max: number, stored = storedRange(volume.data)): Histogram {
  const counts = new Array<number>(HISTOGRAM_BINS).fill(0);
  const { data, slope, intercept } = volume;
  const scale = max > min ? HISTOGRAM_BINS / (max - min) : 0;
  const binOf = (v: number) => Math.min(HISTOGRAM_BINS - 1, Math.max(0, Math.floor((v - min) * scale)));
  const range = isIntegerData(volume) ? stored : undefined;
  if (range && range.max - range.min < 1 << 20) {
    // Integers: count each stored value once, then map the distinct values to bins (one pass, no float math).
    const perValue = new Uint32Array(range.max - range.min + 1);
    for (let i = 0; i < data.length; i++) perValue[data[i]! - range.min]!++;
    for (let k = 0; k < perValue.length; k++) if (perValue[k]) counts[binOf((k + range.min) * slope + intercept)]! += perValue[k]!;
    return { min, max, counts };
  }
  for (let i = 0; i < data.length; i++) {
    const v = data[i]! * slope + intercept;
    if (Number.isFinite(v)) counts[binOf(v)]!++;
  }
  return { min, max, counts };
}

/** The physical value below which `fraction` of the voxels lie, read off the histogram. */
export function percentile(histogram: Histogram, fraction: number): number {
  const total = histogram.counts.reduce((a, b) => a + b, 0);
  const width = (histogram.max - histogram.min) / histogram.counts.length;
  let seen = 0;
  for (const [bin, count] of histogram.counts.entries()) {
    if (seen + count >= fraction * total) {
      const within = count > 0 ? (fraction * total - seen) / count : 0;
      return histogram.min + (bin + within) * width;
    }
    seen += count;
  }
  return histogram.max;
}

/**
 * Turns stored values into page codes. 16-bit keeps integer data exactly (code = stored − min);
 * 8-bit stores a window of the physical range (given, the exact range when the integers fit in a
 * byte, else the 0.1–99.9 % percentiles of the histogram).
 */
export function encodeValues(volume: Volume, options: EncodeOptions = {}): Encoded {
  const { min, max } = storedRange(volume.data);
  const { slope, intercept } = volume;
  if (!Number.isFinite(slope) || !Number.isFinite(intercept) || slope === 0) {
    throw new InputError(`the value scaling is unusable (slope ${slope}, intercept ${intercept})`);
  }
  if (min === max) throw new InputError(`the volume is constant (every voxel is ${min * slope + intercept}): there is nothing to render`);
  const physLo = Math.min(min * slope + intercept, max * slope + intercept);
  const physHi = Math.max(min * slope + intercept, max * slope + intercept);
  const histogram = physicalHistogram(volume, physLo, physHi, { min, max });
  const integer = isIntegerData(volume);
  const fitsByte = integer && max - min <= 255;
  // A window can only mean 8-bit pages (16-bit pages keep every value), so it implies them.
  const bits = options.bits ?? (options.window || fitsByte ? 8 : 16);
  const notes: string[] = [];
  const n = volume.data.length;
  const data = volume.data;

  if (bits === 16) {
    if (options.window)
      throw new InputError('--window makes 8-bit pages; it cannot be combined with --bits 16 (16-bit pages keep every value)');
    if (integer && max - min <= 65535) {
      return {
        encoding: { kind: 'gray16', channels: 'gray-16bit' },
        codes: { data, offset: min },
        value: mapping(slope, intercept + min * slope, volume.unit),
        histogram,
        notes,
      };
    }
    const codes = new Uint16Array(n);
    const step = (max - min) / 65535;
    for (let i = 0; i < n; i++) codes[i] = Math.round((data[i]! - min) / step);
    notes.push(`values quantised to 16 bits (step ${step * slope} ${volume.unit || 'units'})`);
    return {
      encoding: { kind: 'gray16', channels: 'gray-16bit' },
      codes,
      value: mapping(step * slope, intercept + min * slope, volume.unit),
      histogram,
      notes,
    };
  }

  let lo: number;
  let hi: number;
  let source: 'given' | 'histogram' | 'range';
  if (options.window) {
    [lo, hi] = options.window;
    if (!(Number.isFinite(lo) && Number.isFinite(hi) && hi > lo))
      throw new InputError(`--window needs LO,HI with LO < HI, got ${lo},${hi}`);
    source = 'given';
  } else if (fitsByte && slope > 0) {
    lo = intercept + min * slope;
    hi = lo + 255 * slope;
    source = 'range';
    // Exact bytes: code = stored − min, and the stored bytes themselves when min is 0.
    const direct = volume.data instanceof Uint8Array && min === 0 ? volume.data : null;
    const codes = direct ?? Uint8Array.from(volume.data, (v) => v - min);
    return {
      encoding: { kind: 'gray8' },
      codes,
      value: { ...mapping(slope, lo, volume.unit), window: { lo, hi, source } },
      histogram,
      notes,
    };
  } else {
    lo = percentile(histogram, 0.001);
    hi = percentile(histogram, 0.999);
    if (!(hi > lo)) [lo, hi] = [physLo, physHi];
    source = 'histogram';
  }
  const codes = new Uint8Array(n);
  const scale = 255 / (hi - lo);
  for (let i = 0; i < n; i++) {
    const code = Math.round((data[i]! * slope + intercept - lo) * scale);
    codes[i] = code < 0 ? 0 : code > 255 ? 255 : code;
  }
  return {
    encoding: { kind: 'gray8' },
    codes,
    value: { ...mapping((hi - lo) / 255, lo, volume.unit), window: { lo, hi, source } },
    histogram,
    notes,
  };
}

function mapping(slope: number, intercept: number, unit: string): ValueMapping {
  return { slope, intercept, unit };
}
