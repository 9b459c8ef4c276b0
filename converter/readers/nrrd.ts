import { latin1 } from '../source';
import { InputError } from '../errors';
import { payload } from '../payload';
import type { ReadContext } from '../read-context';
import { checkAffine, checkDims, fourDNote, voxelsFrom, type Affine, type ScalarType, type Volume, type VoxelArray } from '../volume';

/*
 * NRRD: a "key: value" text header (teem's format spec). The npm readers are unmaintained and
 * read the whole payload as one array without size checks, so the few fields needed are parsed here.
 */

const TYPES: Record<string, ScalarType> = {
  'signed char': 'int8',
  int8: 'int8',
  int8_t: 'int8',
  uchar: 'uint8',
  'unsigned char': 'uint8',
  uint8: 'uint8',
  uint8_t: 'uint8',
  short: 'int16',
  'short int': 'int16',
  'signed short': 'int16',
  'signed short int': 'int16',
  int16: 'int16',
  int16_t: 'int16',
  ushort: 'uint16',
  'unsigned short': 'uint16',
  'unsigned short int': 'uint16',
  uint16: 'uint16',
  uint16_t: 'uint16',
  int: 'int32',
  'signed int': 'int32',
  int32: 'int32',
  int32_t: 'int32',
  uint: 'uint32',
  'unsigned int': 'uint32',
  uint32: 'uint32',
  uint32_t: 'uint32',
  float: 'float32',
  double: 'float64',
};

/** The patient frames NRRD names, as signs that turn them into RAS. */
const SPACES: Record<string, [number, number, number]> = {
  'right-anterior-superior': [1, 1, 1],
  ras: [1, 1, 1],
  'left-anterior-superior': [-1, 1, 1],
  las: [-1, 1, 1],
  'left-posterior-superior': [-1, -1, 1],
  lps: [-1, -1, 1],
  'scanner-xyz': [1, 1, 1],
  '3d-right-handed': [1, 1, 1],
};

/** True when the bytes start with the NRRD magic. */
export function isNrrd(bytes: Uint8Array): boolean {
  return latin1(bytes.subarray(0, 7)) === 'NRRD000';
}

/** The most header a NRRD may have: 3D Slicer's segmentations write several lines a segment, for a hundred segments and more. */
export const MAX_NRRD_HEADER = 1024 * 1024;
const UTF8 = new TextDecoder();

/** A key/value pair's text as written (NRRD escapes a newline and a backslash with a backslash). */
const unescaped = (text: string) => text.replace(/\\(n|\\)/g, (_, c: string) => (c === 'n' ? '\n' : '\\'));

/** The header's fields (lower-case names), its key/value pairs ("key:=value", as written) and where the data begin. */
function parseHeader(bytes: Uint8Array): { fields: Map<string, string>; keys: Map<string, string>; end: number } {
  const fields = new Map<string, string>();
  const keys = new Map<string, string>();
  let offset = bytes.indexOf(0x0a) + 1;
  if (offset <= 0) throw new InputError('NRRD header has no line end');
  while (offset < bytes.byteLength && offset < MAX_NRRD_HEADER) {
    let eol = bytes.indexOf(0x0a, offset);
    if (eol < 0) eol = bytes.byteLength;
    const raw = bytes.subarray(offset, eol);
    const line = latin1(raw).replace(/\r$/, '');
    offset = eol + 1;
    if (line === '') return { fields, keys, end: offset };
    if (line.startsWith('#')) continue;
    // Key/value pairs are UTF-8 (3D Slicer's segment names), the fields ASCII.
    const pair = /^([^:]+):=/.test(line) ? /^([^:]+):=(.*)$/s.exec(UTF8.decode(raw).replace(/\r$/, '')) : null;
    if (pair) {
      keys.set(unescaped(pair[1]!), unescaped(pair[2]!));
      continue;
    }
    const at = line.indexOf(': ');
    if (at < 0) throw new InputError(`NRRD header line is not "field: value": ${line.slice(0, 60)}`);
    fields.set(line.slice(0, at).trim().toLowerCase(), line.slice(at + 2).trim());
  }
  if (fields.has('data file') || fields.has('datafile')) return { fields, keys, end: offset };
  throw new InputError('NRRD header does not end with a blank line');
}

/** The key/value pairs of a NRRD's header ("key:=value"): what 3D Slicer writes of a segmentation's segments. */
export function nrrdKeys(bytes: Uint8Array): Map<string, string> {
  return parseHeader(bytes).keys;
}

function vectors(text: string): Array<[number, number, number] | null> {
  return text.split(/\s+/).map((part) => {
    if (part === 'none') return null;
    const values = part.replace(/[()]/g, '').split(',').map(Number);
    if (values.length !== 3 || !values.every(Number.isFinite)) throw new InputError(`NRRD vector ${part} is not (x,y,z)`);
    return values as [number, number, number];
  });
}

/** NRRD kinds of a spatial axis; any other kind (list, vector, time, ...) is the 4D file's frames. */
const SPATIAL_KINDS = new Set(['domain', 'space']);

/**
 * The axis of a 4D file that is not spatial: the one whose space direction is "none", else whose
 * kind is not spatial, else the last. Only the first or the last is read.
 */
function nonSpatialAxis(fields: Map<string, string>): number {
  const directions = fields.get('space directions')?.split(/\s+/);
  const kinds = fields.get('kinds')?.toLowerCase().split(/\s+/);
  const none = directions?.length === 4 ? directions.indexOf('none') : -1;
  const kind = kinds?.length === 4 ? kinds.findIndex((k) => !SPATIAL_KINDS.has(k)) : -1;
  const axis = none >= 0 ? none : kind >= 0 ? kind : 3;
  if (axis !== 0 && axis !== 3) throw new InputError(`NRRD 4D files are read with their non-spatial axis first or last, not axis ${axis}`);
  return axis;
}

/** Element `first`, `first + n`, `first + 2n`, ... of interleaved values: one frame of a file whose frames are its fastest axis. */
function everyNth(values: VoxelArray, n: number, first: number): VoxelArray {
  const out = new (values.constructor as new (length: number) => VoxelArray)(values.length / n);
  for (let i = 0, j = first; i < out.length; i++, j += n) out[i] = values[j]!;
  return out;
}

/** A NRRD read whole: the volume (a 4D file's chosen frame), every frame's voxels, and the header's key/value pairs. */
export interface NrrdImage {
  volume: Volume;
  /** Each frame of a 4D file (3D Slicer's layers of overlapping segments), or the one volume's voxels. */
  frames: VoxelArray[];
  keys: Map<string, string>;
}

/** Reads a NRRD volume (raw or gzip, attached or detached), a 4D one by its first or last axis. */
export function readNrrd(bytes: Uint8Array, context: ReadContext): Volume {
  return readNrrdImage(bytes, context, false).volume;
}

/** A NRRD with its key/value pairs, and with all of a 4D file's frames where `allFrames` (no note then that one was chosen). */
export function readNrrdImage(bytes: Uint8Array, context: ReadContext, allFrames: boolean): NrrdImage {
  const { limits, frame } = context;
  const { fields, keys, end } = parseHeader(bytes);
  const dimension = Number(fields.get('dimension'));
  if (!(dimension === 3 || dimension === 4)) throw new InputError(`NRRD dimension is ${fields.get('dimension')}; 3 or 4 are supported`);
  const sizes = (fields.get('sizes') ?? '').split(/\s+/).map(Number);
  if (sizes.length !== dimension) throw new InputError(`NRRD sizes "${fields.get('sizes')}" do not match dimension ${dimension}`);
  // A 4D file's non-spatial axis (a DWI's gradients, a sequence's frames) is the last or the first.
  const listAxis = dimension === 4 ? nonSpatialAxis(fields) : -1;
  const dims = sizes.filter((_, axis) => axis !== listAxis) as [number, number, number];
  const frames = dimension === 4 ? sizes[listAxis]! : 1;
  checkDims(sizes, { ...limits, maxVoxels: Number.MAX_SAFE_INTEGER });
  const count = checkDims(dims, limits);
  const type = TYPES[(fields.get('type') ?? '').toLowerCase()];
  if (!type) throw new InputError(`NRRD type ${fields.get('type') ?? '(missing)'} is not supported`);
  const encoding = (fields.get('encoding') ?? '').toLowerCase();
  if (!['raw', 'gzip', 'gz'].includes(encoding))
    throw new InputError(`NRRD encoding ${encoding || '(missing)'} is not supported (raw or gzip)`);
  const bytesPer = { uint8: 1, int8: 1, uint16: 2, int16: 2, uint32: 4, int32: 4, float32: 4, float64: 8 }[type];
  const littleEndian = bytesPer === 1 || (fields.get('endian') ?? 'little').toLowerCase() === 'little';
  const dataFile = fields.get('data file') ?? fields.get('datafile');
  if (dataFile && /^LIST|%/.test(dataFile)) throw new InputError('NRRD with one data file per slice is not supported');
  const chosen = frame ?? 0;
  if (!Number.isInteger(chosen) || chosen < 0 || chosen >= frames) throw new InputError(`--frame ${chosen} is outside 0..${frames - 1}`);
  // Both fields may be spelt with or without their space.
  const lineSkip = Number(fields.get('line skip') ?? fields.get('lineskip') ?? 0);
  if (!Number.isInteger(lineSkip) || lineSkip < 0) throw new InputError('NRRD line skip must be a non-negative integer');
  const byteSkip = Number(fields.get('byte skip') ?? fields.get('byteskip') ?? 0);
  if (!Number.isInteger(byteSkip) || byteSkip < -1)
    throw new InputError('NRRD byte skip must be a non-negative integer, or -1 (the data are the last bytes)');
  const data = payload({
    bytes,
    headerEnd: end,
    source: context.source,
    header: context.file,
    inflaters: context.inflaters,
    ...(dataFile ? { dataFile } : {}),
    compression: encoding === 'raw' ? 'none' : 'gzip',
    limits,
    lineSkip,
    // The byte skip counts decompressed bytes; -1 puts the data at the end, whatever comes before.
    ...(byteSkip === -1 ? { last: frames * count * bytesPer } : {}),
  });
  const skip = Math.max(byteSkip, 0);
  const all = listAxis === 0 ? voxelsFrom(data, skip, frames * count, type, littleEndian) : null;
  const frameVoxels = (k: number) =>
    all ? everyNth(all, frames, k) : voxelsFrom(data, skip + k * count * bytesPer, count, type, littleEndian);
  const read = allFrames ? Array.from({ length: frames }, (_, k) => frameVoxels(k)) : [frameVoxels(chosen)];
  const voxels = read[allFrames ? chosen : 0]!;

  const space = (fields.get('space') ?? '').toLowerCase();
  const signs = space ? SPACES[space] : [1, 1, 1];
  if (!signs) throw new InputError(`NRRD space "${space}" is not supported`);
  const notes: string[] = frames > 1 && !allFrames ? [fourDNote(frames, chosen, frame !== undefined)] : [];
  let columns: Array<[number, number, number]>;
  const directions = fields.get('space directions');
  if (directions) {
    const list = vectors(directions);
    const spatial = list.filter((_, axis) => axis !== listAxis);
    if (spatial.some((v) => v === null) || list.length !== dimension)
      throw new InputError('NRRD space directions must give the three spatial axes (and "none" for a 4D file\'s other one)');
    columns = spatial as Array<[number, number, number]>;
  } else {
    const spacings = (fields.get('spacings') ?? '1 1 1 1')
      .split(/\s+/)
      .map(Number)
      .filter((_, axis) => axis !== listAxis)
      .slice(0, 3);
    columns = [0, 1, 2].map(
      (c) => [0, 1, 2].map((r) => (r === c ? (Number.isFinite(spacings[c]) ? spacings[c]! : 1) : 0)) as [number, number, number],
    );
    notes.push('NRRD without space directions: orientation assumed to be RAS');
  }
  const origin = fields.get('space origin') ? (vectors(fields.get('space origin')!)[0] ?? [0, 0, 0]) : [0, 0, 0];
  const affine = [0, 1, 2].map((r) => [...columns.map((col) => col[r]! * signs[r]!), origin[r]! * signs[r]!]);
  const full = [...affine, [0, 0, 0, 1]] as Affine;
  checkAffine(full, 'the NRRD geometry');
  return { volume: { dims, data: voxels, affine: full, slope: 1, intercept: 0, unit: '', modality: 'OT', notes }, frames: read, keys };
}
