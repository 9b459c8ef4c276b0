import type { Vec3 } from '../contracts/montage';
import { InputError } from './errors';
import type { ColourTable } from './labels/colour-table';

/** The voxel arrays a reader may produce; x runs fastest, then y, then z. */
export type VoxelArray = Uint8Array | Int8Array | Uint16Array | Int16Array | Uint32Array | Int32Array | Float32Array | Float64Array;

/** A row-major 4×4 matrix mapping voxel indices (i, j, k, 1) to patient RAS+ millimetres. */
export type Affine = [number[], number[], number[], number[]];

/** One scalar 3D volume as a reader hands it on: nothing from the source header but this. */
export interface Volume {
  dims: Vec3;
  data: VoxelArray;
  /** Voxel → RAS+ mm (NIfTI's convention; DICOM's LPS is converted by its reader). */
  affine: Affine;
  /** Stored value → physical value. */
  slope: number;
  intercept: number;
  unit: string;
  modality: string;
  /** Things the user should know (first frame of a 4D file taken, orientation assumed, ...). */
  notes: string[];
  /** The source was lossy-compressed (the codec's name): the manifest and the viewer say so. */
  lossy?: string;
  /** A DICOM study's frame of reference and source images, kept only to place a DICOM SEG on it (never written). */
  reference?: DicomReference;
  /** The names and colours a label map's file gives its values (a NIfTI's Caret label table: TotalSegmentator's). */
  labelTable?: ColourTable;
}

/**
 * Where a DICOM study's images lie, as a DICOM SEG names them: its frame of reference, and each
 * source image's ImagePositionPatient (LPS mm) by SOP instance UID (a multi-frame file's frames as
 * `uid#n`, n from 1). Held in memory while converting; no manifest carries it.
 */
export interface DicomReference {
  frameOfReference: string;
  positions: Map<string, [number, number, number]>;
}

/** Hard limits that keep memory and time bounded whatever the input claims. */
export interface Limits {
  maxVoxels: number;
  /** Largest decompressed size accepted from a gzip stream. */
  maxInflatedBytes: number;
}

export const DEFAULT_LIMITS: Limits = {
  maxVoxels: 512 * 1024 * 1024,
  maxInflatedBytes: 2 ** 31 - 1,
};

/** Checks dimensions and the voxel count against the limits; returns the voxel count. */
export function checkDims(dims: readonly number[], limits: Limits): number {
  for (const [axis, n] of dims.entries()) {
    if (!Number.isSafeInteger(n) || n < 1)
      throw new InputError(`dimension ${axis + 1} is ${n}; every dimension must be a positive integer`);
  }
  const count = dims.reduce((a, b) => a * b, 1);
  if (!Number.isSafeInteger(count) || count > limits.maxVoxels) {
    throw new InputError(`the volume claims ${dims.join('×')} voxels, over the limit of ${limits.maxVoxels}`);
  }
  return count;
}

/** The bytes per voxel and the typed-array constructor for each scalar type readers know. */
export const SCALAR_TYPES = {
  uint8: { bytes: 1, make: (b: ArrayBuffer, o: number, n: number) => new Uint8Array(b, o, n) },
  int8: { bytes: 1, make: (b: ArrayBuffer, o: number, n: number) => new Int8Array(b, o, n) },
  uint16: { bytes: 2, make: (b: ArrayBuffer, o: number, n: number) => new Uint16Array(b, o, n) },
  int16: { bytes: 2, make: (b: ArrayBuffer, o: number, n: number) => new Int16Array(b, o, n) },
  uint32: { bytes: 4, make: (b: ArrayBuffer, o: number, n: number) => new Uint32Array(b, o, n) },
  int32: { bytes: 4, make: (b: ArrayBuffer, o: number, n: number) => new Int32Array(b, o, n) },
  float32: { bytes: 4, make: (b: ArrayBuffer, o: number, n: number) => new Float32Array(b, o, n) },
  float64: { bytes: 8, make: (b: ArrayBuffer, o: number, n: number) => new Float64Array(b, o, n) },
} as const;

export type ScalarType = keyof typeof SCALAR_TYPES;

/**
 * `count` voxels of `type` starting at `offset` of `bytes`, in the machine's (little-endian) order:
 * a view when the data is little-endian and aligned, otherwise an aligned copy with bytes swapped
 * as needed. A view shares memory with `bytes`, which callers never modify afterwards.
 */
export function voxelsFrom(bytes: Uint8Array, offset: number, count: number, type: ScalarType, littleEndian: boolean): VoxelArray {
  const { bytes: size, make } = SCALAR_TYPES[type];
  const length = count * size;
  if (offset < 0 || offset + length > bytes.byteLength) {
    throw new InputError(
      `the voxel data is truncated: ${count} voxels of ${type} need ${length} bytes at offset ${offset}, the file has ${Math.max(0, bytes.byteLength - offset)}`,
    );
  }
  const start = bytes.byteOffset + offset;
  if (littleEndian && start % size === 0) return make(bytes.buffer as ArrayBuffer, start, count); // zero-copy view
  const copy = new Uint8Array(length);
  copy.set(bytes.subarray(offset, offset + length));
  if (!littleEndian && size > 1) {
    for (let i = 0; i < length; i += size) copy.subarray(i, i + size).reverse();
  }
  return make(copy.buffer, 0, count);
}

/** The smallest and largest finite stored value; throws when there is none. */
export function storedRange(data: VoxelArray): { min: number; max: number } {
  let min = Infinity;
  let max = -Infinity;
  for (let i = 0; i < data.length; i++) {
    const v = data[i]!;
    if (v < min) min = v;
    if (v > max) max = v;
  }
  if (!Number.isFinite(min) || !Number.isFinite(max)) throw new InputError('the volume holds no finite value');
  return { min, max };
}

/** A diagonal affine (spacing on the diagonal, origin 0), for tests and headers without orientation. */
export function diagonalAffine(spacing: Vec3): Affine {
  return [
    [spacing[0], 0, 0, 0],
    [0, spacing[1], 0, 0],
    [0, 0, spacing[2], 0],
    [0, 0, 0, 1],
  ];
}

/** The determinant of an affine's 3×3 part (voxel volume in mm³, signed). */
export function determinant(affine: Affine): number {
  const [a, b, c] = affine;
  return (
    a![0]! * (b![1]! * c![2]! - b![2]! * c![1]!) -
    a![1]! * (b![0]! * c![2]! - b![2]! * c![0]!) +
    a![2]! * (b![0]! * c![1]! - b![1]! * c![0]!)
  );
}

/** Throws unless every number of the affine is finite and its 3×3 part is invertible. */
export function checkAffine(affine: Affine, what: string): void {
  if (!affine.flat().every(Number.isFinite)) throw new InputError(`${what} holds NaN or infinite numbers`);
  if (!(Math.abs(determinant(affine)) > 1e-12)) throw new InputError(`${what} is degenerate (zero voxel size or collinear axes)`);
}

/**
 * The note a 4D input's conversion carries: how many volumes, which was converted, and (when none
 * was asked for) how to ask for another. `what` says what the volumes are, where the format says.
 */
export function fourDNote(volumes: number, chosen: number, asked: boolean, what = ''): string {
  return `4D series of ${volumes} volumes${what ? ` (${what})` : ''}: converted volume ${chosen}${asked ? '' : ' (use --frame K for another)'}`;
}
