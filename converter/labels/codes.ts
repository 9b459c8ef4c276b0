/**
 * A label map's values as codes: code 0 for the background (value 0), codes 1..n for the distinct
 * other values in ascending order, so any set of integers (not necessarily contiguous, negative,
 * above 65,535) fits 8- or 16-bit pages, and the segment table says which value each code is.
 */
import { MAX_SEGMENTS } from '../../contracts/segmentation';
import { InputError } from '../errors';
import type { Volume } from '../volume';

export interface LabelCodes {
  /** One code a voxel, on the label map's own grid. */
  codes: Uint8Array | Uint16Array;
  /** The value of code k + 1 (ascending). */
  values: number[];
}

/** The label value a stored voxel stands for, refusing any that is not an integer. */
function valueOf(volume: Volume): (stored: number) => number {
  const { slope, intercept } = volume;
  return (stored) => {
    const v = stored * slope + intercept;
    if (!Number.isInteger(v))
      throw new InputError(`the label map holds ${v}, which is not an integer label (a label map holds integer codes, not intensities)`);
    return v;
  };
}

/** The distinct non-zero values of a label map, ascending (refusing non-integers and too many). */
export function labelValues(volume: Volume): number[] {
  const value = valueOf(volume);
  const seen = new Set<number>();
  const { data } = volume;
  let last = Number.NaN;
  for (let i = 0; i < data.length; i++) {
    const stored = data[i]!;
    if (stored === last) continue;
    last = stored;
    const v = value(stored);
    if (v !== 0 && !seen.has(v)) {
      seen.add(v);
      if (seen.size > MAX_SEGMENTS) throw new InputError(`the label map holds more than ${MAX_SEGMENTS} distinct labels`);
    }
  }
  if (seen.size === 0) throw new InputError('the label map holds no label (every voxel is 0)');
  return [...seen].sort((a, b) => a - b);
}

/** The codes of a label map (labelValues, then one code per voxel). */
export function labelCodes(volume: Volume): LabelCodes {
  const values = labelValues(volume);
  const code = new Map(values.map((v, k) => [v, k + 1]));
  code.set(0, 0);
  const value = valueOf(volume);
  const { data } = volume;
  const codes = values.length <= 255 ? new Uint8Array(data.length) : new Uint16Array(data.length);
  let last = Number.NaN;
  let lastCode = 0;
  for (let i = 0; i < data.length; i++) {
    const stored = data[i]!;
    if (stored !== last) {
      last = stored;
      lastCode = code.get(value(stored))!;
    }
    codes[i] = lastCode;
  }
  return { codes, values };
}
