import { NIFTI1, type NIFTI2, readHeader } from 'nifti-reader-js';
import { InputError } from '../errors';
import { caretLabelTable } from '../labels/caret-labels';
import type { ColourTable } from '../labels/colour-table';
import { checkAffine, checkDims, fourDNote, voxelsFrom, type Affine, type Limits, type ScalarType, type Volume } from '../volume';

/** NIfTI datatype codes this reader accepts, with their scalar type. */
const DATATYPES: Record<number, ScalarType> = {
  2: 'uint8',
  4: 'int16',
  8: 'int32',
  16: 'float32',
  64: 'float64',
  256: 'int8',
  512: 'uint16',
  768: 'uint32',
};

const NAMES: Record<number, string> = {
  1: 'binary',
  32: 'complex64',
  128: 'RGB24',
  1024: 'int64',
  1280: 'uint64',
  1536: 'float128',
  1792: 'complex128',
  2048: 'complex256',
  2304: 'RGBA32',
};

/**
 * Which NIfTI version the bytes start with, or null. Checks sizeof_hdr in both byte orders and the
 * magic, which also says whether the voxels follow the header or lie in a .img beside it (`pair`).
 */
export function sniffNifti(bytes: Uint8Array): { version: 1 | 2; pair?: boolean; analyze?: boolean; error?: string } | null {
  if (bytes.byteLength < 4) return null;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const le = view.getInt32(0, true);
  const be = view.getInt32(0, false);
  const size = le === 348 || le === 540 ? le : be === 348 || be === 540 ? be : 0;
  if (size === 0) return null;
  const version = size === 348 ? 1 : 2;
  if (bytes.byteLength < size) return { version, error: `the NIfTI-${version} header is truncated (${bytes.byteLength} of ${size} bytes)` };
  const at = version === 1 ? 344 : 4;
  const magic = String.fromCharCode(...bytes.subarray(at, at + 3));
  if (magic !== (version === 1 ? 'n+1' : 'n+2') || bytes[at + 3] !== 0) {
    if (magic === (version === 1 ? 'ni1' : 'ni2') && bytes[at + 3] === 0) return { version, pair: true };
    // Analyze 7.5, NIfTI-1's ancestor: the same layout for what is read, voxels in a .img beside it.
    if (version === 1 && /^\0*$/.test(magic)) return { version, pair: true, analyze: true };
    return { version, error: `bad NIfTI-${version} magic ${JSON.stringify(magic)} (expected "n+${version}")` };
  }
  return { version };
}

/**
 * An Analyze 7.5 header read as a NIfTI-1 pair's: the fields read (dim, datatype, bitpix, pixdim,
 * vox_offset, and SPM's scale and offset in funused1/2 where NIfTI keeps scl_slope/scl_inter) lie
 * where NIfTI put them; what NIfTI made of the rest (units, qform and sform codes) is cleared, so
 * the volume takes the unoriented fallback, with its note, as nibabel reads Analyze.
 */
function asNiftiPairHeader(header: Uint8Array): void {
  header.set([0x6e, 0x69, 0x31, 0], 344); // "ni1"
  header[123] = 0; // xyzt_units: millimetres (Analyze's funused3)
  header.fill(0, 252, 256); // qform_code, sform_code (Analyze's orient and originator)
}

/** The sform rows (srow_x, srow_y, srow_z) straight from the header bytes. */
function sform(bytes: Uint8Array, version: 1 | 2, littleEndian: boolean): Affine {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const rows = [0, 1, 2].map((r) =>
    [0, 1, 2, 3].map((c) =>
      version === 1 ? view.getFloat32(280 + 16 * r + 4 * c, littleEndian) : view.getFloat64(400 + 32 * r + 8 * c, littleEndian),
    ),
  );
  return [rows[0]!, rows[1]!, rows[2]!, [0, 0, 0, 1]];
}

/**
 * Reads a NIfTI-1 or NIfTI-2 volume (already gunzipped). Takes frame `frame` of a 4D series. The
 * voxels follow the header, or for the header of a .hdr/.img pair are `pairData` (the .img's bytes).
 */
export function readNifti(bytes: Uint8Array, limits: Limits, frame?: number, pairData?: Uint8Array): Volume {
  const sniffed = sniffNifti(bytes);
  if (!sniffed) {
    const size = bytes.byteLength >= 4 ? new DataView(bytes.buffer, bytes.byteOffset).getInt32(0, true) : -1;
    throw new InputError(`not a NIfTI file: sizeof_hdr is ${size} (expected 348 or 540)`);
  }
  if (sniffed.error) throw new InputError(sniffed.error);
  const { version } = sniffed;
  if (sniffed.pair && !pairData)
    throw new InputError(`this is the header of ${sniffed.analyze ? 'an Analyze 7.5' : 'a NIfTI'} .hdr/.img pair; give its .img beside it`);
  // A copy: the input may be a view into a larger (pooled) buffer.
  const headerBytes = Uint8Array.prototype.slice.call(bytes, 0, version === 1 ? 348 : 540).buffer;
  if (sniffed.analyze) asNiftiPairHeader(new Uint8Array(headerBytes));
  let header: NIFTI1 | NIFTI2;
  try {
    header = readHeader(headerBytes, sniffed.pair === true);
  } catch {
    throw new InputError(`the NIfTI-${version} header cannot be read`);
  }
  if (!header) throw new InputError(`the NIfTI-${version} header cannot be read`);
  const dims = header.dims;
  const rank = dims[0]!;
  if (!(rank >= 1 && rank <= 7)) throw new InputError(`NIfTI dim[0] is ${rank}; it must be 1 to 7`);
  const size = [1, 2, 3].map((a) => (a <= rank ? dims[a]! : 1));
  for (let a = 5; a <= rank; a++) {
    if (dims[a]! !== 1) throw new InputError(`NIfTI dimension ${a} is ${dims[a]}; only 3D volumes and 4D series are supported`);
  }
  const frames = rank >= 4 ? dims[4]! : 1;
  checkDims([...size, frames], { ...limits, maxVoxels: Number.MAX_SAFE_INTEGER });
  const count = checkDims(size, limits);
  const type = DATATYPES[header.datatypeCode];
  if (!type) {
    const name = NAMES[header.datatypeCode];
    throw new InputError(
      `NIfTI datatype ${header.datatypeCode}${name ? ` (${name})` : ''} is not supported; use an integer or float scalar type`,
    );
  }
  const bytesPer = { uint8: 1, int8: 1, int16: 2, uint16: 2, int32: 4, uint32: 4, float32: 4, float64: 8 }[type];
  if (header.numBitsPerVoxel !== bytesPer * 8) {
    throw new InputError(`NIfTI bitpix ${header.numBitsPerVoxel} does not match datatype ${type} (${bytesPer * 8} bits)`);
  }
  const pixdim = [1, 2, 3].map((a) => header.pixDims[a]!);
  if (!pixdim.every(Number.isFinite)) throw new InputError(`NIfTI pixdim holds NaN or infinite numbers (${pixdim.join(', ')})`);
  const notes: string[] = [];
  const chosen = frame ?? 0;
  if (!Number.isInteger(chosen) || chosen < 0 || chosen >= frames) throw new InputError(`--frame ${chosen} is outside 0..${frames - 1}`);
  if (frames > 1) notes.push(fourDNote(frames, chosen, frame !== undefined));
  // In a pair, vox_offset is where the voxels start in the .img.
  const voxels = sniffed.pair ? pairData! : bytes;
  const offset = header.vox_offset;
  if (!(Number.isFinite(offset) && offset >= (sniffed.pair ? 0 : version === 1 ? 348 : 540)))
    throw new InputError(`NIfTI vox_offset ${offset} lies inside the header`);
  if (offset > voxels.byteLength)
    throw new InputError(
      `NIfTI vox_offset ${offset} lies past the end of the ${sniffed.pair ? '.img' : 'file'} (${voxels.byteLength} bytes)`,
    );
  const data = voxelsFrom(voxels, offset + chosen * count * bytesPer, count, type, header.littleEndian);

  let slope = header.scl_slope;
  let intercept = header.scl_inter;
  if (!Number.isFinite(slope) || !Number.isFinite(intercept))
    throw new InputError(`NIfTI scl_slope/scl_inter are not finite (${slope}, ${intercept})`);
  if (slope === 0) {
    slope = 1;
    intercept = 0;
  }

  let affine: Affine;
  if (header.sform_code > 0) {
    affine = sform(bytes, version, header.littleEndian);
  } else if (header.qform_code > 0) {
    // nifti-reader-js turns a qform into an affine only for NIfTI-1; its converter serves both.
    const q = header as NIFTI1;
    const qfac = header.pixDims[0]! < 0 ? -1 : 1;
    const rows = NIFTI1.prototype.convertNiftiQFormToNiftiSForm(
      q.quatern_b,
      q.quatern_c,
      q.quatern_d,
      q.qoffset_x,
      q.qoffset_y,
      q.qoffset_z,
      pixdim[0]!,
      pixdim[1]!,
      pixdim[2]!,
      qfac,
    );
    affine = [rows[0]!.slice(0, 4), rows[1]!.slice(0, 4), rows[2]!.slice(0, 4), [0, 0, 0, 1]];
  } else {
    // No orientation at all: nibabel's Analyze fallback (x toward the left, centred), said in a note.
    const d = pixdim.map(Math.abs) as [number, number, number];
    affine = [
      [-d[0], 0, 0, ((size[0]! - 1) / 2) * d[0]],
      [0, d[1], 0, -((size[1]! - 1) / 2) * d[1]],
      [0, 0, d[2], -((size[2]! - 1) / 2) * d[2]],
      [0, 0, 0, 1],
    ];
    notes.push('no qform or sform: orientation assumed (left/right not known from the file)');
  }
  // xyzt_units: spatial unit metres (1) or micrometres (3) become millimetres; unknown (0) means mm.
  const unitScale = { 1: 1000, 3: 0.001 }[header.xyzt_units & 7] ?? 1;
  if (unitScale !== 1) affine = affine.map((row, r) => (r < 3 ? row.map((v) => v * unitScale) : row)) as Affine;
  checkAffine(affine, 'the NIfTI orientation (qform/sform)');
  const labelTable = labelTableIn(bytes, version, header.littleEndian, sniffed.pair ? bytes.byteLength : offset);
  return {
    dims: size as [number, number, number],
    data,
    affine,
    slope,
    intercept,
    unit: '',
    modality: 'OT',
    notes,
    ...(labelTable ? { labelTable } : {}),
  };
}

/**
 * The label table in a NIfTI's header extensions (caret-labels.ts), from the extension after the
 * header up to `end` (the voxels, or a .hdr's end). Walked here rather than by nifti-reader-js,
 * whose walk steps back into the header on an extension of negative size and reads what it finds
 * there as more extensions (tried: one bogus extension from a size of -16). An extension
 * that does not fit ends the walk: they are optional, and the voxels are read all the same.
 */
function labelTableIn(bytes: Uint8Array, version: 1 | 2, littleEndian: boolean, end: number): ColourTable | undefined {
  const first = version === 1 ? 352 : 544;
  if (bytes.byteLength < first || bytes[first - 4] === 0) return undefined;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const stop = Math.min(end, bytes.byteLength);
  for (let at = first; at + 8 <= stop; ) {
    const size = view.getInt32(at, littleEndian);
    if (size < 16 || size % 16 !== 0 || at + size > stop) return undefined;
    // Caret's code is 30; TotalSegmentator writes the same XML under code 0 (unknown). Other codes
    // are other groups' formats (DICOM, AFNI, JSON, ...), not decoded.
    const code = view.getInt32(at + 4, littleEndian);
    const table = code === 30 || code === 0 ? caretLabelTable(UTF8.decode(bytes.subarray(at + 8, at + size))) : null;
    if (table) return table;
    at += size;
  }
  return undefined;
}

const UTF8 = new TextDecoder();
