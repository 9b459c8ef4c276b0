import { closeSync, openSync, readdirSync, readSync, statSync } from 'node:fs';
import { join } from 'node:path';
import dicomParser from 'dicom-parser';
import { InputError } from '../errors';
import { readBounded } from '../files';
import { checkAffine, checkDims, SCALAR_TYPES, voxelsFrom, type Affine, type Limits, type ScalarType, type Volume, type VoxelArray } from '../volume';

type DataSet = ReturnType<typeof dicomParser.parseDicom>;
type V3 = [number, number, number];

/** Uncompressed transfer syntaxes: the only ones read. Compressed ones get a clear refusal. */
const TRANSFER_SYNTAXES: Record<string, { littleEndian: boolean }> = {
  '1.2.840.10008.1.2': { littleEndian: true },
  '1.2.840.10008.1.2.1': { littleEndian: true },
  '1.2.840.10008.1.2.2': { littleEndian: false },
};

/** A pixel flood guard: no real scanner writes slices larger than this many pixels. */
const MAX_SLICE_PIXELS = 8192 * 8192;

/** True when the bytes carry the DICOM preamble ("DICM" at offset 128). */
export function isDicom(bytes: Uint8Array): boolean {
  return bytes.byteLength >= 132 && bytes[128] === 0x44 && bytes[129] === 0x49 && bytes[130] === 0x43 && bytes[131] === 0x4d;
}

function parse(bytes: Uint8Array, what: string): DataSet {
  try {
    return dicomParser.parseDicom(bytes, { untilTag: 'x7fe00010' });
  } catch (err) {
    const reason = typeof err === 'string' ? err : (err as { exception?: string; message?: string }).exception ?? (err as Error).message;
    throw new InputError(`${what} is not a readable DICOM file (${String(reason).replace(/^dicomParser\.\w+: /, '')})`);
  }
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
  rows: number;
  columns: number;
  type: ScalarType;
  littleEndian: boolean;
  orientation: [V3, V3];
  spacing: [number, number];
  position: V3;
  slope: number;
  intercept: number;
  modality: string;
  pixels: () => VoxelArray;
}

/** The pixel description shared by single- and multi-frame files; checks everything before any copy. */
function pixelFormat(ds: DataSet, what: string, frames: number, fileBytes = ds.byteArray.byteLength): { rows: number; columns: number; type: ScalarType; littleEndian: boolean; offset: number } {
  const syntax = ds.string('x00020010') ?? '1.2.840.10008.1.2';
  const ts = TRANSFER_SYNTAXES[syntax];
  if (!ts) throw new InputError(`${what} uses transfer syntax ${syntax}, which is compressed or not supported; decompress it first (e.g. gdcmconv --raw)`);
  const pixel = ds.elements['x7fe00010'];
  if (!pixel) throw new InputError(`${what} has no pixel data`);
  const rows = ds.uint16('x00280010') ?? 0;
  const columns = ds.uint16('x00280011') ?? 0;
  if (rows < 1 || columns < 1) throw new InputError(`${what} has ${rows} rows and ${columns} columns`);
  if (rows * columns > MAX_SLICE_PIXELS) throw new InputError(`${what} claims ${columns}×${rows} pixels per slice, over the limit of ${MAX_SLICE_PIXELS}`);
  const samples = ds.uint16('x00280002') ?? 1;
  if (samples !== 1) throw new InputError(`${what} has ${samples} samples per pixel; only grayscale is supported`);
  const bits = ds.uint16('x00280100') ?? 0;
  const signed = (ds.uint16('x00280103') ?? 0) === 1;
  const type: ScalarType | undefined = bits === 8 ? (signed ? 'int8' : 'uint8') : bits === 16 ? (signed ? 'int16' : 'uint16') : bits === 32 ? (signed ? 'int32' : 'uint32') : undefined;
  if (!type) throw new InputError(`${what} has ${bits} bits allocated; 8, 16 or 32 are supported`);
  const expected = rows * columns * (bits / 8) * frames;
  if (pixel.length !== expected && !(pixel.length === expected + 1 && expected % 2 === 1)) {
    throw new InputError(`${what}'s pixel data is ${pixel.length} bytes, but ${frames} frame(s) of ${columns}×${rows}×${bits} bits need ${expected}`);
  }
  if (pixel.dataOffset + expected > fileBytes) throw new InputError(`${what}'s pixel data is truncated`);
  return { rows, columns, type, littleEndian: ts.littleEndian, offset: pixel.dataOffset };
}

function rescale(ds: DataSet): { slope: number; intercept: number } {
  const slope = ds.floatString('x00281053') ?? 1;
  const intercept = ds.floatString('x00281052') ?? 0;
  if (!Number.isFinite(slope) || !Number.isFinite(intercept) || slope === 0) throw new InputError(`RescaleSlope/RescaleIntercept are unusable (${slope}, ${intercept})`);
  return { slope, intercept };
}

/** Reads `length` bytes at `position` of a file. */
function readRange(path: string, position: number, length: number): Uint8Array {
  const out = new Uint8Array(length);
  const fd = openSync(path, 'r');
  try {
    let done = 0;
    while (done < length) {
      const n = readSync(fd, out, done, length - done, position + done);
      if (n === 0) throw new InputError(`${path} ended early`);
      done += n;
    }
  } finally {
    closeSync(fd);
  }
  return out;
}

const HEAD_BYTES = 64 * 1024;

/**
 * One slice of a series: only its header is read here (the first 64 KiB, or all of it when the
 * header is longer); its pixels are read from the file when the volume is assembled, so a series
 * costs the volume and one slice of memory, not every file at once.
 */
function readSlice(path: string, what: string, limits: Limits): Slice | null {
  const size = statSync(path).size;
  if (size > limits.maxInflatedBytes) throw new InputError(`${what} is ${size} bytes, over the limit of ${limits.maxInflatedBytes}`);
  let head = readRange(path, 0, Math.min(size, HEAD_BYTES));
  if (!isDicom(head)) return null;
  let ds: DataSet;
  try {
    ds = dicomParser.parseDicom(head, { untilTag: 'x7fe00010' });
  } catch {
    head = readBounded(path, limits);
    ds = parse(head, what);
  }
  if ((ds.intString('x00280008') ?? 1) > 1) throw new InputError(`${what} is a multi-frame file; convert it on its own, not inside a series folder`);
  const format = pixelFormat(ds, what, 1, size);
  const iop = numbers(ds, 'x00200037', 6, what);
  const orientation: [V3, V3] = [iop.slice(0, 3) as V3, iop.slice(3, 6) as V3];
  const spacing = numbers(ds, 'x00280030', 2, what) as [number, number];
  const position = numbers(ds, 'x00200032', 3, what) as V3;
  const { slope, intercept } = rescale(ds);
  const key = [ds.string('x0020000e') ?? '', format.rows, format.columns, format.type, iop.map((v) => v.toFixed(4)).join(','), spacing.map((v) => v.toFixed(4)).join(',')].join('|');
  const bytesPerSlice = format.rows * format.columns * SCALAR_TYPES[format.type].bytes;
  return {
    key,
    ...format,
    orientation,
    spacing,
    position,
    slope,
    intercept,
    modality: (ds.string('x00080060') ?? 'OT').trim() || 'OT',
    pixels: () => voxelsFrom(readRange(path, format.offset, bytesPerSlice), 0, format.rows * format.columns, format.type, format.littleEndian),
  };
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
    throw new InputError(`${what} is missing slices: a gap of ${largest.toFixed(2)} mm after slice ${at + 1}, where the others are ${smallest.toFixed(2)} mm apart`);
  }
  const mean = (distances.at(-1)! - distances[0]!) / (distances.length - 1);
  // Scanners round positions (often to 0.1 mm), so gaps jitter a little around the true spacing.
  const tolerance = Math.max(0.025 * mean, 0.1);
  if (gaps.some((g) => Math.abs(g - mean) > tolerance)) {
    throw new InputError(`${what} has uneven slice spacing (${smallest.toFixed(3)} to ${largest.toFixed(3)} mm apart)`);
  }
  return mean;
}

/** Reads a folder holding exactly one DICOM series, ordered by position along the slice normal. */
export function readDicomSeries(folder: string, limits: Limits): Volume {
  const files = readdirSync(folder)
    .filter((name) => name.toUpperCase() !== 'DICOMDIR' && !name.startsWith('.'))
    .map((name) => join(folder, name))
    .filter((path) => statSync(path).isFile());
  const slices: Slice[] = [];
  for (const path of files) {
    const slice = readSlice(path, `slice ${path.slice(folder.length + 1)}`, limits);
    if (slice) slices.push(slice);
  }
  if (slices.length === 0) throw new InputError(`${folder} holds no DICOM file`);
  const first = slices[0]!;
  const mixed = slices.find((s) => s.key !== first.key);
  if (mixed) throw new InputError(`${folder} mixes series: slices differ in series, size, pixel type, orientation or pixel spacing`);
  const [row, col] = first.orientation;
  const normal = cross(row, col);
  slices.sort((a, b) => dot(a.position, normal) - dot(b.position, normal));
  const distances = slices.map((s) => dot(s.position, normal));
  checkSpacing(distances, folder);
  const dims: V3 = [first.columns, first.rows, slices.length];
  const count = checkDims(dims, limits);
  const origin = slices[0]!.position;
  const last = slices.at(-1)!.position;
  const step: V3 = slices.length > 1 ? ([0, 1, 2].map((r) => (last[r]! - origin[r]!) / (slices.length - 1)) as V3) : (normal.map((v) => v) as V3);
  const perSlice = first.rows * first.columns;
  const sameScale = slices.every((s) => s.slope === first.slope && s.intercept === first.intercept);
  const Typed = { uint8: Uint8Array, int8: Int8Array, uint16: Uint16Array, int16: Int16Array, uint32: Uint32Array, int32: Int32Array, float32: Float32Array, float64: Float64Array }[first.type];
  const data: VoxelArray = sameScale ? new Typed(count) : new Float32Array(count);
  slices.forEach((s, z) => {
    const px = s.pixels();
    if (sameScale) data.set(px, z * perSlice);
    else for (let i = 0; i < perSlice; i++) data[z * perSlice + i] = px[i]! * s.slope + s.intercept;
  });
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
    notes: sameScale ? [] : ['slices carry different rescale values: converted to physical values per slice'],
  };
}

/** Reads one DICOM file: a single slice, or a multi-frame volume (enhanced or legacy). */
export function readDicomFile(bytes: Uint8Array, limits: Limits, frame?: number): Volume {
  const what = 'the DICOM file';
  const ds = parse(bytes, what);
  const frames = ds.intString('x00280008') ?? 1;
  if (!(frames >= 1)) throw new InputError(`${what} claims ${frames} frames`);
  if (frame !== undefined) throw new InputError('--frame applies to 4D NIfTI, NRRD and MetaImage input, not DICOM');
  const format = pixelFormat(ds, what, frames);
  const shared = ds.elements['x52009229']?.items?.[0]?.dataSet;
  const perFrame = ds.elements['x52009230']?.items ?? [];
  const fromGroup = (group: DataSet | undefined, seq: string, tag: string, n: number) => {
    const item = group?.elements[seq]?.items?.[0]?.dataSet;
    return item?.string(tag) ? numbers(item, tag, n, what) : undefined;
  };
  const iop = fromGroup(shared, 'x00209116', 'x00200037', 6) ?? fromGroup(perFrame[0]?.dataSet, 'x00209116', 'x00200037', 6) ?? numbers(ds, 'x00200037', 6, what);
  const spacing = (fromGroup(shared, 'x00289110', 'x00280030', 2) ?? fromGroup(perFrame[0]?.dataSet, 'x00289110', 'x00280030', 2) ?? numbers(ds, 'x00280030', 2, what)) as [number, number];
  const row = iop.slice(0, 3) as V3;
  const col = iop.slice(3, 6) as V3;
  const normal = cross(row, col);
  let positions: V3[];
  if (perFrame.length === frames && frames > 1) {
    positions = perFrame.map((item) => (fromGroup(item.dataSet, 'x00209113', 'x00200032', 3) ?? numbers(ds, 'x00200032', 3, what)) as V3);
  } else {
    const origin = numbers(ds, 'x00200032', 3, what) as V3;
    const gap = ds.floatString('x00180088') ?? ds.floatString('x00180050') ?? 1;
    positions = Array.from({ length: frames }, (_, k) => origin.map((v, r) => v + normal[r]! * gap * k) as V3);
  }
  const order = positions.map((p, k) => ({ k, d: dot(p, normal) })).sort((a, b) => a.d - b.d);
  checkSpacing(order.map((o) => o.d), what);
  const dims: V3 = [format.columns, format.rows, frames];
  const count = checkDims(dims, limits);
  const all = voxelsFrom(bytes, format.offset, count, format.type, format.littleEndian);
  const perSlice = format.rows * format.columns;
  const data = new (all.constructor as new (n: number) => VoxelArray)(count);
  order.forEach(({ k }, z) => data.set(all.subarray(k * perSlice, (k + 1) * perSlice), z * perSlice));
  const origin = positions[order[0]!.k]!;
  const last = positions[order.at(-1)!.k]!;
  const step: V3 = frames > 1 ? ([0, 1, 2].map((r) => (last[r]! - origin[r]!) / (frames - 1)) as V3) : normal;
  const rescaleGroup = shared?.elements['x00289145']?.items?.[0]?.dataSet;
  const { slope, intercept } = rescaleGroup?.string('x00281053') ? rescale(rescaleGroup) : rescale(ds);
  const affine = affineFrom(row, col, spacing, origin, step);
  checkAffine(affine, 'the DICOM geometry');
  const modality = (ds.string('x00080060') ?? 'OT').trim() || 'OT';
  return { dims, data, affine, slope, intercept, unit: modality === 'CT' ? 'HU' : '', modality, notes: [] };
}
