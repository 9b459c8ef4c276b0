/**
 * A DICOM dataset's pixel data, native or encapsulated, as stored values: frames cut from the
 * fragments, decoded (codecs/decode.ts), masked to the bits stored and sign-extended, MONOCHROME1
 * turned into MONOCHROME2 semantics. Pure (no file access): the readers hand in parsed datasets.
 */
import dicomParser from 'dicom-parser';
import { CodecError, decodeFrame, type CodecModules } from '../codecs/decode';
import { needsWasm, transferSyntax, type TransferSyntax } from '../codecs/syntaxes';
import { InputError } from '../errors';
import { inflateRawCapped } from '../inflate';
import { voxelsFrom, type ScalarType, type VoxelArray } from '../volume';
import { TAG } from './dicom-tags';

type DataSet = ReturnType<typeof dicomParser.parseDicom>;

/** A pixel flood guard: no real scanner writes slices larger than this many pixels. */
export const MAX_SLICE_PIXELS = 8192 * 8192;

/** How a dataset's pixels are stored, checked before any is read. */
export interface PixelFormat {
  rows: number;
  columns: number;
  bitsAllocated: 8 | 16 | 32;
  bitsStored: number;
  signed: boolean;
  /** The stored values' array type once masked and sign-extended. */
  type: ScalarType;
  syntax: TransferSyntax;
  /** MONOCHROME1: low values are bright; inverted here so that high values are. */
  inverted: boolean;
  /** Stored values that mean "no data" (PixelPaddingValue, to PixelPaddingRangeLimit): they become the volume's minimum. */
  padding: [number, number] | null;
  /** The source says it was lossy-compressed before (LossyImageCompression 01). */
  lossyBefore: boolean;
}

/** The transfer syntax of a file, from its meta group. */
export function syntaxOf(ds: DataSet, what: string): TransferSyntax {
  return transferSyntax(ds.string(TAG.TransferSyntaxUID) ?? '1.2.840.10008.1.2', what, (m) => new InputError(m));
}

/** Parses a whole DICOM file (a deflated dataset inflated, within `maxInflated` bytes). */
export function parseDicomBytes(bytes: Uint8Array, what: string, maxInflated: number, untilPixels = false): DataSet {
  try {
    return dicomParser.parseDicom(bytes, {
      ...(untilPixels ? { untilTag: TAG.PixelData } : {}),
      inflater: (array: Uint8Array, position: number) => {
        const inflated = inflateCapped(array.subarray(position), maxInflated - position, what);
        const full = new Uint8Array(position + inflated.length);
        full.set(array.subarray(0, position));
        full.set(inflated, position);
        return full;
      },
    } as Parameters<typeof dicomParser.parseDicom>[1]);
  } catch (err) {
    if (err instanceof InputError) throw err;
    const reason = typeof err === 'string' ? err : ((err as { exception?: string; message?: string }).exception ?? (err as Error).message);
    throw new InputError(`${what} is not a readable DICOM file (${plainReason(String(reason))})`);
  }
}

/**
 * The parser's complaint in the reader's words: an element that runs past the end of the file is
 * a truncated or damaged file, whatever the parser's function and parameter were called.
 */
export function plainReason(reason: string): string {
  const missing = /missing required meta header attribute (\w{4},\w{4})/.exec(reason);
  if (missing) return `its file meta information lacks element (${missing[1]})`;
  if (/overrun|position|length|offset|range/i.test(reason)) return 'an element runs past the end of the file: it is truncated or damaged';
  return reason.replace(/^dicomParser[.:]\w+: /, '');
}

/** Raw DEFLATE within a size cap (a small deflated file must not inflate to gigabytes). */
function inflateCapped(deflated: Uint8Array, cap: number, what: string): Uint8Array {
  return inflateRawCapped(deflated, cap, {
    tooLarge: () => new InputError(`${what}'s deflated dataset inflates past the limit of ${cap} bytes`),
    truncated: () => new InputError(`${what}'s deflated dataset is truncated`),
    corrupt: () => new InputError(`${what}'s deflated dataset is damaged`),
  });
}

/** The pixel description of a dataset; refuses colour, odd bit depths and unknown syntaxes with one plain line. */
export function pixelFormat(ds: DataSet, what: string): PixelFormat {
  const syntax = syntaxOf(ds, what);
  const rows = ds.uint16(TAG.Rows) ?? 0;
  const columns = ds.uint16(TAG.Columns) ?? 0;
  if (!ds.elements[TAG.PixelData] && rows < 1 && columns < 1)
    throw new InputError(`${what} holds no image (no pixel data, rows or columns): a report, a plan or another object that is not a scan`);
  if (rows < 1 || columns < 1) throw new InputError(`${what} has ${rows} rows and ${columns} columns`);
  if (rows * columns > MAX_SLICE_PIXELS)
    throw new InputError(`${what} claims ${columns}×${rows} pixels per slice, over the limit of ${MAX_SLICE_PIXELS}`);
  const colour = colourOf(ds);
  if (colour) throw new InputError(`${what} is a colour image (${colour}); Tessera reads grayscale volumes only`);
  const photometric = (ds.string(TAG.PhotometricInterpretation) ?? 'MONOCHROME2').trim().toUpperCase();
  const bitsAllocated = ds.uint16(TAG.BitsAllocated) ?? 0;
  if (bitsAllocated !== 8 && bitsAllocated !== 16 && bitsAllocated !== 32)
    throw new InputError(`${what} has ${bitsAllocated} bits allocated; 8, 16 or 32 are supported`);
  const bitsStored = ds.uint16(TAG.BitsStored) ?? bitsAllocated;
  if (!(bitsStored >= 1 && bitsStored <= bitsAllocated))
    throw new InputError(`${what} stores ${bitsStored} bits in ${bitsAllocated} allocated`);
  const highBit = ds.uint16(TAG.HighBit) ?? bitsStored - 1;
  if (highBit !== bitsStored - 1)
    throw new InputError(`${what} has its high bit at ${highBit} for ${bitsStored} bits stored; only low-aligned pixel data is supported`);
  const signed = (ds.uint16(TAG.PixelRepresentation) ?? 0) === 1;
  const type: ScalarType =
    bitsAllocated === 8 ? (signed ? 'int8' : 'uint8') : bitsAllocated === 16 ? (signed ? 'int16' : 'uint16') : signed ? 'int32' : 'uint32';
  const inverted = photometric === 'MONOCHROME1';
  const paddingValue = paddingTag(ds, TAG.PixelPaddingValue, signed);
  const paddingLimit = paddingTag(ds, TAG.PixelPaddingRangeLimit, signed);
  // Padding is stated in stored values; MONOCHROME1 values are turned over before it is looked for.
  const turn = (v: number) => (inverted ? storedRange(bitsStored, signed).reduce((a, b) => a + b) - v : v);
  const ends = paddingValue === undefined ? null : [turn(paddingValue), turn(paddingLimit ?? paddingValue)];
  const padding: [number, number] | null = ends ? [Math.min(...ends), Math.max(...ends)] : null;
  const lossyBefore = (ds.string(TAG.LossyImageCompression) ?? '').trim() === '01';
  return { rows, columns, bitsAllocated, bitsStored, signed, type, syntax, inverted, padding, lossyBefore };
}

/** How a colour image's pixels are stored ('RGB, 3 samples per pixel'), or null for a grayscale one. */
export function colourOf(ds: DataSet): string | null {
  const photometric = (ds.string(TAG.PhotometricInterpretation) ?? 'MONOCHROME2').trim().toUpperCase();
  const samples = ds.uint16(TAG.SamplesPerPixel) ?? 1;
  return samples !== 1 || !['MONOCHROME1', 'MONOCHROME2'].includes(photometric) ? `${photometric}, ${samples} samples per pixel` : null;
}

/** The smallest and largest value `bits` stored bits hold. */
function storedRange(bits: number, signed: boolean): [number, number] {
  return signed ? [-(2 ** (bits - 1)), 2 ** (bits - 1) - 1] : [0, 2 ** bits - 1];
}

/** A US or SS padding tag (its VR follows the pixel representation; implicit VR files do not say). */
function paddingTag(ds: DataSet, tag: string, signed: boolean): number | undefined {
  const element = ds.elements[tag];
  if (!element || element.length < 2) return undefined;
  return signed ? ds.int16(tag) : ds.uint16(tag);
}

/**
 * Where native pixel data of `frames` frames starts, after checking that it is as long as the
 * format says and lies within the file's `fileBytes`. Bytes after the last frame, fewer than one
 * frame's, are padding some writers leave (the value's even length, or a block size) and are
 * ignored; a frame's worth or more means the frame count or the format is wrong, and is refused.
 */
export function nativePixelOffset(pixel: dicomParser.Element, f: PixelFormat, frames: number, what: string, fileBytes: number): number {
  const perFrame = f.rows * f.columns * (f.bitsAllocated / 8);
  const expected = perFrame * frames;
  if (pixel.length < expected || pixel.length - expected >= Math.max(perFrame, 2)) {
    throw new InputError(
      `${what}'s pixel data is ${pixel.length} bytes, but ${frames} frame(s) of ${f.columns}×${f.rows}×${f.bitsAllocated} bits need ${expected}`,
    );
  }
  if (pixel.dataOffset + expected > fileBytes) throw new InputError(`${what}'s pixel data is truncated`);
  return pixel.dataOffset;
}

/** Frame `index` of `frames` as stored values, and whether it was decoded from a lossy codestream. */
export function readFrame(
  ds: DataSet,
  f: PixelFormat,
  index: number,
  frames: number,
  what: string,
  codecs: CodecModules | null,
): { values: VoxelArray; lossy: boolean } {
  const pixel = ds.elements[TAG.PixelData];
  if (!pixel) throw new InputError(`${what} has no pixel data`);
  const perFrame = f.rows * f.columns;
  const bytesPerSample = f.bitsAllocated / 8;
  let bytes: Uint8Array;
  let lossy = f.syntax.lossy === 'always' || f.lossyBefore;
  if (f.syntax.codec === 'native') {
    if (pixel.encapsulatedPixelData) throw new InputError(`${what} has encapsulated pixel data under a native transfer syntax`);
    const offset = nativePixelOffset(pixel, f, frames, what, ds.byteArray.byteLength);
    const values = voxelsFrom(ds.byteArray, offset + index * perFrame * bytesPerSample, perFrame, f.type, f.syntax.littleEndian);
    return { values: toStored(values, f), lossy };
  }
  if (!pixel.encapsulatedPixelData || !pixel.fragments?.length)
    throw new InputError(`${what} has no encapsulated frames under ${f.syntax.name}`);
  if (!codecs && needsWasm(f.syntax.codec)) throw new Error('the codecs were not loaded');
  let frame: Uint8Array;
  try {
    frame = encapsulatedFrame(ds, pixel, index, frames);
  } catch (err) {
    throw new InputError(
      `${what}'s frame ${index + 1} cannot be found in its fragments (${typeof err === 'string' ? err : (err as Error).message})`,
    );
  }
  try {
    const decoded = decodeFrame(
      f.syntax.codec,
      frame,
      { rows: f.rows, columns: f.columns, bitsAllocated: f.bitsAllocated, bitsStored: f.bitsStored },
      codecs!,
    );
    bytes = decoded.bytes;
    lossy ||= decoded.lossy;
  } catch (err) {
    if (err instanceof CodecError) throw new InputError(`${what}: ${err.message}`);
    throw err;
  }
  return { values: toStored(voxelsFrom(bytes, 0, perFrame, f.type, true), f), lossy };
}

/** One frame's codestream from the fragments: all of them for a single frame, else by the offset table or one fragment a frame. */
export function encapsulatedFrame(ds: DataSet, pixel: dicomParser.Element, index: number, frames: number): Uint8Array {
  const fragments = pixel.fragments!;
  if (frames === 1) return dicomParser.readEncapsulatedPixelDataFromFragments(ds, pixel, 0, fragments.length) as Uint8Array;
  if (pixel.basicOffsetTable?.length) return dicomParser.readEncapsulatedImageFrame(ds, pixel, index) as Uint8Array;
  if (fragments.length === frames) return dicomParser.readEncapsulatedPixelDataFromFragments(ds, pixel, index, 1) as Uint8Array;
  // JPEG frames can be told apart by their start-of-image markers.
  return dicomParser.readEncapsulatedImageFrame(ds, pixel, index, dicomParser.createJPEGBasicOffsetTable(ds, pixel)) as Uint8Array;
}

/**
 * Stored values of `bitsStored` bits: the bits above masked off (they may carry overlays or
 * noise), the sign extended from bit bitsStored - 1 for signed data, and MONOCHROME1 turned over
 * within the stored range so that high values are bright, as in MONOCHROME2.
 */
export function toStored(
  values: VoxelArray,
  f: Pick<PixelFormat, 'bitsAllocated' | 'bitsStored' | 'signed' | 'inverted' | 'type'>,
): VoxelArray {
  const partial = f.bitsStored < f.bitsAllocated;
  if (!partial && !f.inverted) return values;
  const out = values.slice() as VoxelArray;
  const mask = 2 ** f.bitsStored - 1;
  const signBit = 2 ** (f.bitsStored - 1);
  const [lo, hi] = storedRange(f.bitsStored, f.signed);
  for (let i = 0; i < out.length; i++) {
    let v = out[i]!;
    if (partial) {
      // The pattern as unsigned, masked, then read as signed where it is.
      const pattern = (v < 0 ? v + 2 ** f.bitsAllocated : v) % (mask + 1);
      v = f.signed && pattern >= signBit ? pattern - 2 * signBit : pattern;
    }
    out[i] = f.inverted ? lo + hi - v : v;
  }
  return out;
}

/**
 * Padding values become the smallest value that is not padding, so "no data" shows as the
 * volume's minimum rather than as a spike or a hole (in place). Returns how many voxels changed.
 */
export function replacePadding(data: VoxelArray, padding: [number, number] | null): number {
  if (!padding) return 0;
  const [p0, p1] = padding;
  let min = Infinity;
  for (let i = 0; i < data.length; i++) {
    const v = data[i]!;
    if ((v < p0 || v > p1) && v < min) min = v;
  }
  if (!Number.isFinite(min)) return 0;
  let changed = 0;
  for (let i = 0; i < data.length; i++) {
    const v = data[i]!;
    if (v >= p0 && v <= p1 && v !== min) {
      data[i] = min;
      changed++;
    }
  }
  return changed;
}

/** One frame of a stack, as read: its stored values and its own rescale. */
export interface StackFrame {
  values: VoxelArray;
  lossy: boolean;
  slope: number;
  intercept: number;
}

/**
 * Stacks `count` frames of `perFrame` voxels into a volume: the stored values as they are when
 * every frame shares one rescale, else physical values per frame in float32. Padding becomes the
 * volume's smallest other value either way (kept apart as NaN until that is known).
 */
export function stackFrames(
  count: number,
  perFrame: number,
  padding: [number, number] | null,
  sameScale: boolean,
  frame: (z: number) => StackFrame,
): { data: VoxelArray; padded: number; lossy: boolean } {
  let data: VoxelArray | null = null;
  let lossy = false;
  for (let z = 0; z < count; z++) {
    const { values, lossy: lossyFrame, slope, intercept } = frame(z);
    lossy ||= lossyFrame;
    data ??= sameScale ? new (values.constructor as new (n: number) => VoxelArray)(count * perFrame) : new Float32Array(count * perFrame);
    if (sameScale) data.set(values, z * perFrame);
    else
      for (let i = 0; i < perFrame; i++)
        data[z * perFrame + i] = padding && values[i]! >= padding[0] && values[i]! <= padding[1] ? NaN : values[i]! * slope + intercept;
  }
  const volume = data!;
  return { data: volume, padded: sameScale ? replacePadding(volume, padding) : replaceNaN(volume as Float32Array), lossy };
}

/** NaN (padding) set to the smallest number in place; how many were. */
function replaceNaN(data: Float32Array): number {
  let min = Infinity;
  for (const v of data) if (v < min) min = v;
  let changed = 0;
  for (let i = 0; i < data.length; i++) {
    if (Number.isNaN(data[i]!)) {
      data[i] = Number.isFinite(min) ? min : 0;
      changed++;
    }
  }
  return changed;
}

/** What the user should know of how the pixels were read: padding, MONOCHROME1, a lossy source. */
export function pixelNotes(f: PixelFormat, padded: number, lossy: boolean): string[] {
  return [
    ...(padded ? [`${padded} padding voxels (PixelPaddingValue) set to the volume's minimum`] : []),
    ...(f.inverted ? ['MONOCHROME1 pixels inverted to MONOCHROME2 (high values bright)'] : []),
    ...(lossy ? [`lossy-compressed source (${f.syntax.name}): fine detail may differ from the original`] : []),
  ];
}

/** RescaleSlope and RescaleIntercept (1 and 0 when absent), refused when unusable. */
export function rescale(ds: DataSet): { slope: number; intercept: number } {
  const slope = ds.floatString(TAG.RescaleSlope) ?? 1;
  const intercept = ds.floatString(TAG.RescaleIntercept) ?? 0;
  if (!Number.isFinite(slope) || !Number.isFinite(intercept) || slope === 0)
    throw new InputError(`RescaleSlope/RescaleIntercept are unusable (${slope}, ${intercept})`);
  return { slope, intercept };
}
