import dicomParser from 'dicom-parser';
import type { CodecModules } from '../codecs/decode';
import { needsWasm, TRANSFER_SYNTAXES } from '../codecs/syntaxes';
import { InputError } from '../errors';
import { readWhole, type InputSource, type SourceFile } from '../source';
import { checkAffine, checkDims, voxelsFrom, type Affine, type Limits, type ScalarType, type Volume, type VoxelArray } from '../volume';
import {
  nativePixelOffset,
  parseDicomBytes,
  pixelFormat,
  pixelNotes,
  readFrame,
  stackFrames,
  syntaxOf,
  toStored,
  type PixelFormat,
} from './dicom-pixels';

type DataSet = ReturnType<typeof dicomParser.parseDicom>;
type V3 = [number, number, number];

/** True when the bytes carry the DICOM preamble ("DICM" at offset 128). */
export function isDicom(bytes: Uint8Array): boolean {
  return bytes.byteLength >= 132 && bytes[128] === 0x44 && bytes[129] === 0x49 && bytes[130] === 0x43 && bytes[131] === 0x4d;
}

const dot = (a: V3, b: V3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: V3, b: V3): V3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

function numbers(ds: DataSet, tag: string, count: number, what: string): number[] {
  const text = ds.string(tag);
  const values = (text ?? '').split('\\').map(Number);
  if (!text || values.length < count || !values.slice(0, count).every(Number.isFinite)) {
    throw new InputError(`${what} lacks a usable ${tagName(tag)}`);
  }
  return values.slice(0, count);
}

function tagName(tag: string): string {
  return { x00200032: 'ImagePositionPatient', x00200037: 'ImageOrientationPatient', x00280030: 'PixelSpacing' }[tag] ?? tag;
}

/** What every slice of a series must share, and its own position and pixels. */
interface Slice {
  key: string;
  seriesUid: string;
  description: string;
  rows: number;
  columns: number;
  type: ScalarType;
  format: PixelFormat;
  orientation: [V3, V3];
  spacing: [number, number];
  position: V3;
  slope: number;
  intercept: number;
  modality: string;
  /** Its stored values (read from the file when the volume is assembled), and whether they were lossy-compressed. */
  pixels: () => { values: VoxelArray; lossy: boolean };
}

function rescale(ds: DataSet): { slope: number; intercept: number } {
  const slope = ds.floatString('x00281053') ?? 1;
  const intercept = ds.floatString('x00281052') ?? 0;
  if (!Number.isFinite(slope) || !Number.isFinite(intercept) || slope === 0)
    throw new InputError(`RescaleSlope/RescaleIntercept are unusable (${slope}, ${intercept})`);
  return { slope, intercept };
}

const HEAD_BYTES = 64 * 1024;

/**
 * One slice of a series: only its header is read here (the first 64 KiB, or all of it when the
 * header is longer); its pixels are read from the file when the volume is assembled, so a series
 * costs the volume and one slice of memory, not every file at once.
 */
function readSlice(file: SourceFile, what: string, limits: Limits, codecs: CodecModules | null): Slice | null {
  const size = file.size;
  if (size > limits.maxInflatedBytes) throw new InputError(`${what} is ${size} bytes, over the limit of ${limits.maxInflatedBytes}`);
  let head = file.read(0, Math.min(size, HEAD_BYTES));
  if (!isDicom(head)) return null;
  let ds: DataSet;
  try {
    ds = dicomParser.parseDicom(head, { untilTag: 'x7fe00010' });
  } catch {
    ds = parseDicomBytes((head = readWhole(file, limits)), what, limits.maxInflatedBytes, true);
  }
  // A deflated dataset is read whole (its header is inside the deflated stream).
  if (syntaxOf(ds, what).deflated) ds = parseDicomBytes(readWhole(file, limits), what, limits.maxInflatedBytes, true);
  if ((ds.intString('x00280008') ?? 1) > 1)
    throw new InputError(`${what} is a multi-frame file; convert it on its own, not inside a series folder`);
  const format = pixelFormat(ds, what);
  const native = format.syntax.codec === 'native' && !format.syntax.deflated && !ds.elements['x7fe00010']?.encapsulatedPixelData;
  const iop = numbers(ds, 'x00200037', 6, what);
  const orientation: [V3, V3] = [iop.slice(0, 3) as V3, iop.slice(3, 6) as V3];
  const spacing = numbers(ds, 'x00280030', 2, what) as [number, number];
  const position = numbers(ds, 'x00200032', 3, what) as V3;
  const { slope, intercept } = rescale(ds);
  const key = [
    ds.string('x0020000e') ?? '',
    format.rows,
    format.columns,
    format.type,
    iop.map((v) => v.toFixed(4)).join(','),
    spacing.map((v) => v.toFixed(4)).join(','),
  ].join('|');
  return {
    key,
    seriesUid: (ds.string('x0020000e') ?? '').trim(),
    description: (ds.string('x0008103e') ?? '').trim().slice(0, 64),
    rows: format.rows,
    columns: format.columns,
    type: format.type,
    format,
    orientation,
    spacing,
    position,
    slope,
    intercept,
    modality: (ds.string('x00080060') ?? 'OT').trim() || 'OT',
    // Read only now, so a series costs the volume and one file of memory: native pixel data by its
    // offset (no second parse), encapsulated or deflated data from the whole file parsed to its end.
    pixels: () =>
      native
        ? nativePixels(file, ds, format, what)
        : readFrame(parseDicomBytes(readWhole(file, limits), what, limits.maxInflatedBytes), format, 0, 1, what, codecs),
  };
}

/** A native slice's pixels read by their offset in the file (no second parse), checked as readFrame checks them. */
function nativePixels(file: SourceFile, ds: DataSet, format: PixelFormat, what: string): { values: VoxelArray; lossy: boolean } {
  const pixel = ds.elements['x7fe00010'];
  if (!pixel) throw new InputError(`${what} has no pixel data`);
  const offset = nativePixelOffset(pixel, format, 1, what, file.size);
  const values = voxelsFrom(
    file.read(offset, format.rows * format.columns * (format.bitsAllocated / 8)),
    0,
    format.rows * format.columns,
    format.type,
    format.syntax.littleEndian,
  );
  return { values: toStored(values, format), lossy: format.lossyBefore };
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
function checkSpacing(distances: number[], what: string): number {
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
 * Refuses a stack whose slices move sideways as they advance (a gantry-tilted CT): read as a
 * regular grid it would be sheared, so the line says by how much and where to look.
 */
function checkTilt(positions: V3[], normal: V3, what: string): void {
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

/** A series found in a folder: what --list-series prints (no patient identifier). */
export interface SeriesInfo {
  /** 1-based, in the order listed (by description, then UID). */
  index: number;
  uid: string;
  modality: string;
  description: string;
  /** Columns × rows of its slices (the first slice's, when they differ). */
  size: string;
  slices: number;
  /** A stack of at least three parallel slices of one size: a volume, not a localiser or a single image. */
  volume: boolean;
}

/** Whether a file's first bytes name a transfer syntax that needs a WebAssembly codec (the meta group is read, nothing more). */
export function wasmSyntax(head: Uint8Array): boolean {
  try {
    // The file meta group alone: the dataset after it may be cut anywhere in these first bytes.
    const uid = dicomParser.readPart10Header(head).string('x00020010') ?? '';
    return Object.hasOwn(TRANSFER_SYNTAXES, uid) && needsWasm(TRANSFER_SYNTAXES[uid]!.codec);
  } catch {
    return false;
  }
}

/** The DICOM slices under a folder, grouped by series and described. */
function seriesUnder(source: InputSource, limits: Limits, codecs: CodecModules | null): Array<{ info: SeriesInfo; slices: Slice[] }> {
  const folder = source.name;
  const groups = new Map<string, Slice[]>();
  for (const file of source.files()) {
    const slice = readSlice(file, `slice ${file.path}`, limits, codecs);
    if (!slice) continue;
    const group = groups.get(slice.seriesUid) ?? [];
    group.push(slice);
    groups.set(slice.seriesUid, group);
  }
  if (groups.size === 0) throw new InputError(`${folder} holds no DICOM file`);
  return [...groups.entries()]
    .map(([uid, slices]) => ({ uid, slices, first: slices[0]! }))
    .sort((a, b) => a.first.description.localeCompare(b.first.description) || a.uid.localeCompare(b.uid))
    .map(({ uid, slices, first }, i) => ({
      slices,
      info: {
        index: i + 1,
        uid,
        modality: first.modality,
        description: first.description,
        size: `${first.columns}×${first.rows}`,
        slices: slices.length,
        volume: slices.length >= 3 && slices.every((s) => s.key === first.key),
      },
    }));
}

/** The series in a folder (a disc export, with or without DICOMDIR), for --list-series. */
export function listDicomSeries(source: InputSource, limits: Limits): SeriesInfo[] {
  // Headers only: no pixels are read (compressed series need no codecs to be listed).
  return seriesUnder(source, limits, null).map((s) => s.info);
}

/** One line per series, as --list-series prints it and a refusal lists them. */
export function describeSeries(list: SeriesInfo[]): string {
  return list
    .map(
      (s) =>
        `  ${s.index}. ${s.uid}  ${s.modality}  ${s.description ? `"${s.description}"` : '(no description)'}  ${s.size}, ${s.slices} slice${s.slices === 1 ? '' : 's'}${s.volume ? '' : ' (not a volume)'}`,
    )
    .join('\n');
}

/**
 * Reads one DICOM series from a folder, ordered by position along the slice normal: the one
 * `series` names (its number in the list or its UID), else the only volume series there is.
 */
export function readDicomSeries(source: InputSource, limits: Limits, codecs: CodecModules | null = null, series?: string): Volume {
  const folder = source.name;
  const found = seriesUnder(source, limits, codecs);
  let chosen: (typeof found)[number] | undefined;
  if (series !== undefined) {
    chosen = found.find((s) => s.info.uid === series || String(s.info.index) === series);
    if (!chosen) throw new InputError(`no series ${series} in ${folder}; it holds:\n${describeSeries(found.map((s) => s.info))}`);
  } else {
    const volumes = found.filter((s) => s.info.volume);
    if (found.length === 1) chosen = found[0];
    else if (volumes.length === 1) chosen = volumes[0];
    else
      throw new InputError(
        `${folder} holds ${found.length} series; choose one with --series N (or its UID):\n${describeSeries(found.map((s) => s.info))}`,
      );
  }
  const slices = chosen!.slices;
  const skipped = found.length - 1;
  const first = slices[0]!;
  const mixed = slices.find((s) => s.key !== first.key);
  if (mixed)
    throw new InputError(
      `series ${chosen!.info.index} (${chosen!.info.uid}) mixes slices that differ in size, pixel type, orientation or pixel spacing`,
    );
  const [row, col] = first.orientation;
  const normal = cross(row, col);
  slices.sort((a, b) => dot(a.position, normal) - dot(b.position, normal));
  const distances = slices.map((s) => dot(s.position, normal));
  checkSpacing(distances, folder);
  checkTilt(
    slices.map((s) => s.position),
    normal,
    folder,
  );
  const dims: V3 = [first.columns, first.rows, slices.length];
  checkDims(dims, limits);
  const origin = slices[0]!.position;
  const last = slices.at(-1)!.position;
  const step: V3 =
    slices.length > 1 ? ([0, 1, 2].map((r) => (last[r]! - origin[r]!) / (slices.length - 1)) as V3) : (normal.map((v) => v) as V3);
  const perSlice = first.rows * first.columns;
  const sameScale = slices.every((s) => s.slope === first.slope && s.intercept === first.intercept);
  const { data, padded, lossy } = stackFrames(slices.length, perSlice, first.format.padding, sameScale, (z) => ({
    ...slices[z]!.pixels(),
    slope: slices[z]!.slope,
    intercept: slices[z]!.intercept,
  }));
  const affine = affineFrom(row, col, first.spacing, origin, step);
  checkAffine(affine, 'the DICOM geometry');
  const modality = first.modality;
  return {
    dims,
    data,
    affine,
    slope: sameScale ? first.slope : 1,
    intercept: sameScale ? first.intercept : 0,
    unit: modality === 'CT' ? 'HU' : '',
    modality,
    ...(lossy ? { lossy: first.format.syntax.name } : {}),
    notes: [
      ...(skipped ? [`series ${chosen!.info.index} of ${found.length} read (${chosen!.info.uid}); the others were left out`] : []),
      ...(sameScale ? [] : ['slices carry different rescale values: converted to physical values per slice']),
      ...pixelNotes(first.format, padded, lossy),
    ],
  };
}

/** Reads one DICOM file: a single slice, or a multi-frame volume (enhanced or legacy). */
export function readDicomFile(bytes: Uint8Array, limits: Limits, frame?: number, codecs: CodecModules | null = null): Volume {
  const what = 'the DICOM file';
  const ds = parseDicomBytes(bytes, what, limits.maxInflatedBytes);
  const frames = ds.intString('x00280008') ?? 1;
  if (!(frames >= 1)) throw new InputError(`${what} claims ${frames} frames`);
  if (frame !== undefined) throw new InputError('--frame applies to 4D NIfTI, NRRD and MetaImage input, not DICOM');
  const format = pixelFormat(ds, what);
  const shared = ds.elements['x52009229']?.items?.[0]?.dataSet;
  const perFrame = ds.elements['x52009230']?.items ?? [];
  const item = (group: DataSet | undefined, seq: string) => group?.elements[seq]?.items?.[0]?.dataSet;
  const fromGroup = (group: DataSet | undefined, seq: string, tag: string, n: number) => {
    const found = item(group, seq);
    return found?.string(tag) ? numbers(found, tag, n, what) : undefined;
  };
  /** A functional group's value for frame k: its own (per-frame), else the shared one, else the top level's. */
  const groupValue = (k: number, seq: string, tag: string, n: number, top: () => number[] | undefined) =>
    fromGroup(perFrame[k]?.dataSet, seq, tag, n) ?? fromGroup(shared, seq, tag, n) ?? top();
  const iopOf = (k: number) => groupValue(k, 'x00209116', 'x00200037', 6, () => numbers(ds, 'x00200037', 6, what))!;
  const spacingOf = (k: number) => groupValue(k, 'x00289110', 'x00280030', 2, () => numbers(ds, 'x00280030', 2, what))!;
  const iop = iopOf(0);
  const spacing = spacingOf(0) as [number, number];
  for (let k = 1; k < perFrame.length; k++) {
    if (iopOf(k).some((v, i) => Math.abs(v - iop[i]!) > 1e-4))
      throw new InputError(`${what}'s frame ${k + 1} has another orientation than frame 1; only one stack of parallel frames is read`);
    if (spacingOf(k).some((v, i) => Math.abs(v - spacing[i]!) > 1e-4))
      throw new InputError(`${what}'s frame ${k + 1} has another pixel spacing than frame 1`);
  }
  const row = iop.slice(0, 3) as V3;
  const col = iop.slice(3, 6) as V3;
  const normal = cross(row, col);
  let positions: V3[];
  if (perFrame.length === frames && frames > 1) {
    positions = perFrame.map((it) => (fromGroup(it.dataSet, 'x00209113', 'x00200032', 3) ?? numbers(ds, 'x00200032', 3, what)) as V3);
  } else {
    const origin = numbers(ds, 'x00200032', 3, what) as V3;
    const gap = ds.floatString('x00180088') ?? ds.floatString('x00180050') ?? 1;
    positions = Array.from({ length: frames }, (_, k) => origin.map((v, r) => v + normal[r]! * gap * k) as V3);
  }
  const order = positions.map((p, k) => ({ k, d: dot(p, normal) })).sort((a, b) => a.d - b.d);
  checkSpacing(
    order.map((o) => o.d),
    what,
  );
  checkTilt(
    order.map((o) => positions[o.k]!),
    normal,
    what,
  );
  const dims: V3 = [format.columns, format.rows, frames];
  checkDims(dims, limits);
  // Rescale per frame (the Pixel Value Transformation group), else shared, else the top level's.
  const rescaleOf = (k: number) => {
    const group = item(perFrame[k]?.dataSet, 'x00289145') ?? item(shared, 'x00289145');
    return group?.string('x00281053') ? rescale(group) : rescale(ds);
  };
  const scales = Array.from({ length: frames }, (_, k) => rescaleOf(k));
  const sameScale = scales.every((r) => r.slope === scales[0]!.slope && r.intercept === scales[0]!.intercept);
  const perSlice = format.rows * format.columns;
  const {
    data: volumeData,
    padded,
    lossy,
  } = stackFrames(frames, perSlice, format.padding, sameScale, (z) => {
    const k = order[z]!.k;
    return { ...readFrame(ds, format, k, frames, what, codecs), ...scales[k]! };
  });
  const origin = positions[order[0]!.k]!;
  const last = positions[order.at(-1)!.k]!;
  const step: V3 = frames > 1 ? ([0, 1, 2].map((r) => (last[r]! - origin[r]!) / (frames - 1)) as V3) : normal;
  const affine = affineFrom(row, col, spacing, origin, step);
  checkAffine(affine, 'the DICOM geometry');
  const modality = (ds.string('x00080060') ?? 'OT').trim() || 'OT';
  return {
    dims,
    data: volumeData,
    affine,
    slope: sameScale ? scales[0]!.slope : 1,
    intercept: sameScale ? scales[0]!.intercept : 0,
    unit: modality === 'CT' ? 'HU' : '',
    modality,
    ...(lossy ? { lossy: format.syntax.name } : {}),
    notes: [
      ...(sameScale ? [] : ['frames carry different rescale values: converted to physical values per frame']),
      ...pixelNotes(format, padded, lossy),
    ],
  };
}
