/**
 * DICOM geometry, shared by the series reader and the multi-frame reader: the patient-frame
 * attributes as numbers, the checks a stack of slices must pass (even spacing, no gaps, no gantry
 * tilt) and the ending both readers share, a checked stack made a volume with its affine.
 */
import type dicomParser from 'dicom-parser';
import { InputError } from '../errors';
import { checkAffine, checkDims, type Affine, type DicomReference, type Limits, type Volume, type VoxelArray } from '../volume';
import { pixelNotes, stackFrames, type PixelFormat } from './dicom-pixels';
import { TAG, tagName } from './dicom-tags';

export type DataSet = ReturnType<typeof dicomParser.parseDicom>;
export type V3 = [number, number, number];

export const dot = (a: V3, b: V3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a: V3, b: V3): V3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

/** An attribute's text, trimmed ('' where the dataset or the attribute is missing). */
export const textOf = (ds: DataSet | undefined, tag: string): string => (ds?.string(tag) ?? '').trim();

/** The items of a sequence attribute, as datasets (none where it is missing). */
export const itemsOf = (ds: DataSet, tag: string): DataSet[] =>
  (ds.elements[tag]?.items ?? []).flatMap((i) => (i.dataSet ? [i.dataSet] : []));

/** The first `count` numbers of a multi-valued attribute, or an error naming it. */
export function numbers(ds: DataSet, tag: string, count: number, what: string): number[] {
  const text = ds.string(tag);
  const values = (text ?? '').split('\\').map(Number);
  if (!text || values.length < count || !values.slice(0, count).every(Number.isFinite)) {
    throw new InputError(`${what} lacks a usable ${tagName(tag)}`);
  }
  return values.slice(0, count);
}

/**
 * Builds the voxel → RAS affine from the first slice's geometry and the step between slices.
 * DICOM's patient frame is LPS; negating its first two rows gives RAS.
 */
function affineFrom(row: V3, col: V3, spacing: [number, number], origin: V3, step: V3): Affine {
  // PixelSpacing is (between rows, between columns): column index i moves along `row` by spacing[1].
  const lps = [0, 1, 2].map((r) => [row[r]! * spacing[1], col[r]! * spacing[0], step[r]!, origin[r]!]);
  return [lps[0]!.map((v) => -v), lps[1]!.map((v) => -v), lps[2]!, [0, 0, 0, 1]];
}

/** Checks slice positions along the normal: even spacing, no gaps, no duplicates. Returns the step. */
export function checkSpacing(distances: number[], what: string): number {
  if (distances.length < 2) return 1;
  const gaps = distances.slice(1).map((d, i) => d - distances[i]!);
  if (gaps.some((g) => g < 1e-3)) throw new InputError(`${what} has two slices at the same position; it mixes series or repeats a slice`);
  const smallest = Math.min(...gaps);
  const largest = Math.max(...gaps);
  if (largest > smallest * 1.5) {
    const at = gaps.indexOf(largest);
    throw new InputError(
      `${what} is missing slices: a gap of ${largest.toFixed(2)} mm after slice ${at + 1}, where the others are ${smallest.toFixed(2)} mm apart`,
    );
  }
  const mean = (distances.at(-1)! - distances[0]!) / (distances.length - 1);
  // Scanners round positions (often to 0.1 mm), so gaps jitter a little around the true spacing.
  const tolerance = Math.max(0.025 * mean, 0.1);
  if (gaps.some((g) => Math.abs(g - mean) > tolerance)) {
    throw new InputError(`${what} has uneven slice spacing (${smallest.toFixed(3)} to ${largest.toFixed(3)} mm apart)`);
  }
  return mean;
}

/**
 * A multi-frame file's functional groups (PS3.3 C.7.6.16): for frame k and a group's sequence,
 * the frame's own item, else the shared one.
 */
export function frameGroups(ds: DataSet) {
  const shared = ds.elements[TAG.SharedFunctionalGroupsSequence]?.items?.[0]?.dataSet;
  const perFrame = ds.elements[TAG.PerFrameFunctionalGroupsSequence]?.items ?? [];
  const first = (group: DataSet | undefined, seq: string) => group?.elements[seq]?.items?.[0]?.dataSet;
  return {
    /** How many frames the per-frame sequence describes. */
    frames: perFrame.length,
    own: (k: number, seq: string) => first(perFrame[k]?.dataSet, seq),
    /** The frame's own item, else the shared one. */
    item: (k: number, seq: string) => first(perFrame[k]?.dataSet, seq) ?? first(shared, seq),
  };
}

/**
 * Refuses a stack whose slices move sideways as they advance (a gantry-tilted CT): read as a
 * regular grid it would be sheared, so the line says by how much and where to look.
 */
export function checkTilt(positions: V3[], normal: V3, what: string): void {
  if (positions.length < 2) return;
  const first = positions[0]!;
  const last = positions.at(-1)!;
  const step: V3 = [0, 1, 2].map((r) => last[r]! - first[r]!) as V3;
  const length = Math.hypot(...step);
  if (length === 0) return;
  const degrees = (Math.acos(Math.min(1, Math.abs(dot(step, normal)) / (length * Math.hypot(...normal)))) * 180) / Math.PI;
  if (degrees > 0.5) {
    throw new InputError(
      `${what} is tilted: its slices advance ${degrees.toFixed(1)}° off their own normal (a gantry tilt); Tessera reads regular grids only, so resample the series first (e.g. with a DICOM tool that corrects gantry tilt)`,
    );
  }
}

/** A stack of parallel slices, ordered along their normal: what the ending needs of it. */
export interface OrderedStack {
  /** What the messages call it. */
  what: string;
  row: V3;
  col: V3;
  /** PixelSpacing: between rows, between columns. */
  spacing: [number, number];
  /** Each slice's ImagePositionPatient, in order along the normal. */
  positions: V3[];
  format: PixelFormat;
  modality: string;
  /** The z-th slice's stored values and rescale. */
  slice(z: number): { values: VoxelArray; lossy: boolean; slope: number; intercept: number };
  /** Whether every slice has the first one's rescale. */
  sameScale: boolean;
  first: { slope: number; intercept: number };
  /** What the reader says first (which series was read), and what it says of per-slice rescales. */
  notes: string[];
  perSliceScaleNote: string;
  /** The study's frame of reference and source images (for placing a DICOM SEG), when it has one. */
  reference?: DicomReference;
}

/** The ending both readers share: spacing and tilt checked, the size held to the limits, the slices stacked, the affine made and checked. */
export function stackVolume(stack: OrderedStack, limits: Limits): Volume {
  const { what, row, col, positions, format, sameScale, first, modality } = stack;
  const normal = cross(row, col);
  checkSpacing(
    positions.map((p) => dot(p, normal)),
    what,
  );
  checkTilt(positions, normal, what);
  const count = positions.length;
  const dims: V3 = [format.columns, format.rows, count];
  checkDims(dims, limits);
  const origin = positions[0]!;
  const last = positions.at(-1)!;
  const step: V3 = count > 1 ? ([0, 1, 2].map((r) => (last[r]! - origin[r]!) / (count - 1)) as V3) : normal;
  const { data, padded, lossy } = stackFrames(count, format.rows * format.columns, format.padding, sameScale, stack.slice);
  const affine = affineFrom(row, col, stack.spacing, origin, step);
  checkAffine(affine, 'the DICOM geometry');
  return {
    dims,
    data,
    affine,
    slope: sameScale ? first.slope : 1,
    intercept: sameScale ? first.intercept : 0,
    unit: modality === 'CT' ? 'HU' : '',
    modality,
    ...(lossy ? { lossy: format.syntax.name } : {}),
    ...(stack.reference ? { reference: stack.reference } : {}),
    notes: [...stack.notes, ...(sameScale ? [] : [stack.perSliceScaleNote]), ...pixelNotes(format, padded, lossy)],
  };
}
