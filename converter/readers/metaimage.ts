import { latin1 } from '../source';
import { InputError } from '../errors';
import { payload } from '../payload';
import type { ReadContext } from '../read-context';
import { checkAffine, checkDims, fourDNote, voxelsFrom, type Affine, type ScalarType, type Volume } from '../volume';

/*
 * MetaImage (.mha / .mhd + raw) is a plain "Key = Value" text header. No maintained npm reader
 * exists (ITK's own is C++/wasm), and the fields needed here are a dozen lines of parsing.
 */

const ELEMENT_TYPES: Record<string, ScalarType> = {
  MET_UCHAR: 'uint8',
  MET_CHAR: 'int8',
  MET_USHORT: 'uint16',
  MET_SHORT: 'int16',
  MET_UINT: 'uint32',
  MET_INT: 'int32',
  MET_FLOAT: 'float32',
  MET_DOUBLE: 'float64',
};

const HEADER_LIMIT = 64 * 1024;

/** True when the file starts like a MetaImage header. */
export function isMetaImage(bytes: Uint8Array): boolean {
  const head = latin1(bytes.subarray(0, 256));
  return /^\s*(ObjectType|NDims|Comment|ObjectSubType)\s*=/i.test(head);
}

/** Parses the header; returns its fields (keys lower-cased) and where the header ends. */
function parseHeader(bytes: Uint8Array): { fields: Map<string, string>; end: number } {
  const fields = new Map<string, string>();
  let offset = 0;
  while (offset < bytes.byteLength && offset < HEADER_LIMIT) {
    let eol = bytes.indexOf(0x0a, offset);
    if (eol < 0) eol = bytes.byteLength;
    const line = latin1(bytes.subarray(offset, eol)).trim();
    offset = eol + 1;
    if (!line) continue;
    const match = /^([A-Za-z0-9_]+)\s*=\s*(.*)$/.exec(line);
    if (!match) throw new InputError(`MetaImage header line is not "Key = Value": ${line.slice(0, 60)}`);
    const key = match[1]!.toLowerCase();
    fields.set(key, match[2]!.trim());
    if (key === 'elementdatafile') return { fields, end: offset };
  }
  throw new InputError('MetaImage header has no ElementDataFile line');
}

function numberList(fields: Map<string, string>, key: string, count: number): number[] | undefined {
  const text = fields.get(key);
  if (text === undefined) return undefined;
  const values = text.split(/\s+/).map(Number);
  if (values.length < count || !values.slice(0, count).every(Number.isFinite))
    throw new InputError(`MetaImage ${key} needs ${count} numbers, got "${text}"`);
  return values.slice(0, count);
}

/** Reads a MetaImage volume. Directions and origin are in ITK's LPS frame, turned into RAS here. */
export function readMetaImage(bytes: Uint8Array, context: ReadContext): Volume {
  const { limits, frame } = context;
  const { fields, end } = parseHeader(bytes);
  const ndims = Number(fields.get('ndims'));
  if (!(ndims === 3 || ndims === 4 || ndims === 2))
    throw new InputError(`MetaImage NDims is ${fields.get('ndims')}; 2, 3 or 4 are supported`);
  const size = numberList(fields, 'dimsize', ndims);
  if (!size) throw new InputError('MetaImage header has no DimSize');
  const dims = [size[0]!, size[1]!, size[2] ?? 1] as [number, number, number];
  const frames = ndims === 4 ? size[3]! : 1;
  checkDims([...dims, frames], { ...limits, maxVoxels: Number.MAX_SAFE_INTEGER });
  const count = checkDims(dims, limits);
  const typeName = fields.get('elementtype') ?? '';
  const type = ELEMENT_TYPES[typeName];
  if (!type) throw new InputError(`MetaImage ElementType ${typeName || '(missing)'} is not supported`);
  if ((fields.get('elementnumberofchannels') ?? '1') !== '1')
    throw new InputError('MetaImage with several channels per voxel is not supported');
  const msb = /^true$/i.test(fields.get('binarydatabyteordermsb') ?? fields.get('elementbyteordermsb') ?? 'false');
  const compressed = /^true$/i.test(fields.get('compresseddata') ?? 'false');
  const dataFile = fields.get('elementdatafile') ?? '';
  if (/^LIST/i.test(dataFile) || /%/.test(dataFile)) throw new InputError('MetaImage with one data file per slice is not supported');
  const spacing = numberList(fields, 'elementspacing', 3) ?? numberList(fields, 'elementsize', 3) ?? [1, 1, 1];
  const origin = numberList(fields, 'offset', 3) ?? numberList(fields, 'origin', 3) ?? numberList(fields, 'position', 3) ?? [0, 0, 0];
  const matrix = numberList(fields, 'transformmatrix', 9) ??
    numberList(fields, 'rotation', 9) ??
    numberList(fields, 'orientation', 9) ?? [1, 0, 0, 0, 1, 0, 0, 0, 1];
  const chosen = frame ?? 0;
  if (!Number.isInteger(chosen) || chosen < 0 || chosen >= frames) throw new InputError(`--frame ${chosen} is outside 0..${frames - 1}`);
  // Bytes before the voxels in the data file (another format's header); -1: the voxels are its last bytes.
  const headerSize = Number(fields.get('headersize') ?? 0);
  if (!Number.isInteger(headerSize) || headerSize < -1 || (headerSize === -1 && compressed))
    throw new InputError(
      `MetaImage HeaderSize must be a non-negative integer, or -1 for uncompressed data (got "${fields.get('headersize')}")`,
    );
  const bytesPer = { uint8: 1, int8: 1, uint16: 2, int16: 2, uint32: 4, int32: 4, float32: 4, float64: 8 }[type];
  const data = payload({
    bytes,
    headerEnd: end,
    source: context.source,
    header: context.file,
    inflaters: context.inflaters,
    ...(/^LOCAL$/i.test(dataFile) ? {} : { dataFile }),
    compression: compressed ? 'zlib' : 'none',
    limits,
    ...(headerSize > 0 ? { skipBytes: headerSize } : {}),
    ...(headerSize === -1 ? { last: frames * count * bytesPer } : {}),
  });
  const voxels = voxelsFrom(data, chosen * count * bytesPer, count, type, !msb);
  // TransformMatrix holds the direction of voxel axis c in elements 3c..3c+2 (ITK's MetaImageIO).
  const lpsToRas = [-1, -1, 1];
  const affine = [0, 1, 2].map((r) => [
    ...[0, 1, 2].map((c) => matrix[3 * c + r]! * spacing[c]! * lpsToRas[r]!),
    origin[r]! * lpsToRas[r]!,
  ]);
  const full = [...affine, [0, 0, 0, 1]] as Affine;
  checkAffine(full, 'the MetaImage geometry');
  const notes = frames > 1 ? [fourDNote(frames, chosen, frame !== undefined)] : [];
  const modality = (fields.get('modality') ?? '').replace(/^MET_MOD_/, '') || 'OT';
  return { dims, data: voxels, affine: full, slope: 1, intercept: 0, unit: modality === 'CT' ? 'HU' : '', modality, notes };
}
