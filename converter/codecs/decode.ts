/**
 * Decoding one encapsulated frame into its stored samples, with well-kept codecs: libjpeg-turbo,
 * CharLS, OpenJPEG and OpenJPH as the WebAssembly builds published for Cornerstone, the JavaScript
 * JPEG-lossless decoder, and RLE written here (rle.ts). Pure: the WebAssembly modules are handed
 * in (load-node.ts loads them for the CLI), so the same code can run in a browser worker.
 */
import { Decoder as JpegLosslessDecoder } from 'jpeg-lossless-decoder-js';
import { inflateRawCapped } from '../inflate';
import { decodeRle } from './rle';
import type { Codec } from './syntaxes';

/** What a codec module's decoder offers (the Cornerstone builds share this shape). */
interface WasmDecoder {
  getEncodedBuffer(length: number): Uint8Array;
  getDecodedBuffer(): Uint8Array;
  readHeader?(): void;
  decode(): void;
  getFrameInfo(): { width: number; height: number; bitsPerSample: number; componentCount: number; isSigned?: boolean };
  getIsReversible?(): boolean;
  getNearLossless?(): number;
  delete?(): void;
}
type DecoderClass = new () => WasmDecoder;

/** The loaded WebAssembly codecs. */
export interface CodecModules {
  jpeg: DecoderClass;
  jpegLs: DecoderClass;
  j2k: DecoderClass;
  htj2k: DecoderClass;
}

/** What the dataset says each frame holds. */
export interface FrameFormat {
  rows: number;
  columns: number;
  bitsAllocated: 8 | 16 | 32;
  bitsStored: number;
}

export interface DecodedFrame {
  /** The samples as little-endian bytes of bitsAllocated / 8 each (bit patterns; sign and masking come after). */
  bytes: Uint8Array;
  /** Whether this frame's codestream lost information (an irreversible transform, near-lossless, JPEG's DCT). */
  lossy: boolean;
}

export class CodecError extends Error {
  override name = 'CodecError';
}

/** Runs one WebAssembly decoder on a frame and checks that what it made is what the dataset says. */
function runWasm(
  Decoder: DecoderClass,
  frame: Uint8Array,
  f: FrameFormat,
  name: string,
): { bytes: Uint8Array; decoder: WasmDecoder; bits: number } {
  const decoder = new Decoder();
  try {
    decoder.getEncodedBuffer(frame.length).set(frame);
    decoder.decode();
    const info = decoder.getFrameInfo();
    if (info.componentCount !== 1)
      throw new CodecError(`the ${name} frame has ${info.componentCount} components; only grayscale is supported`);
    if (info.width !== f.columns || info.height !== f.rows)
      throw new CodecError(`the ${name} frame is ${info.width}×${info.height}, the dataset says ${f.columns}×${f.rows}`);
    const bytesPerSample = info.bitsPerSample > 8 ? 2 : 1;
    if (bytesPerSample * 8 > f.bitsAllocated)
      throw new CodecError(`the ${name} frame has ${info.bitsPerSample}-bit samples, more than the ${f.bitsAllocated} bits allocated`);
    const decoded = decoder.getDecodedBuffer();
    if (decoded.length !== f.rows * f.columns * bytesPerSample)
      throw new CodecError(`the ${name} frame decoded to ${decoded.length} bytes, not ${f.rows * f.columns * bytesPerSample}`);
    return { bytes: widen(decoded.slice(), bytesPerSample, f.bitsAllocated / 8), decoder, bits: info.bitsPerSample };
  } catch (err) {
    decoder.delete?.();
    if (err instanceof CodecError) throw err;
    // The codecs throw their own errors, strings, or numbers (an exception's address in the
    // module's memory, which says nothing to a reader) on a damaged codestream.
    const why = typeof err === 'object' && err && 'message' in err ? String((err as Error).message) : typeof err === 'string' ? err : '';
    throw new CodecError(
      `the ${name} frame could not be decoded (${why || 'its codestream is damaged or uses a feature the decoder lacks'})`,
    );
  }
}

/** Samples of `from` bytes each widened to `to` bytes (little-endian, zero-filled). */
function widen(bytes: Uint8Array, from: number, to: number): Uint8Array {
  if (from === to) return bytes;
  const out = new Uint8Array((bytes.length / from) * to);
  for (let i = 0, o = 0; i < bytes.length; i += from, o += to) for (let k = 0; k < from; k++) out[o + k] = bytes[i + k]!;
  return out;
}

/**
 * A copy of a JPEG lossless frame with one byte of zeros before its end marker (EOI). The decoder
 * (jpeg-lossless-decoder-js 2.1) reads a byte ahead while it decodes a Huffman code; where that byte
 * is the end marker, it takes the last sample's code for the marker and gives 0 for that pixel (seen
 * on WG04's CT2_JPLL, which dcmtk decodes exactly, and on about one synthetic image in twenty).
 * The byte only lengthens the padding after the last code, which nothing decodes.
 */
function byteBeforeEnd(frame: Uint8Array): Uint8Array<ArrayBuffer> {
  // The end marker, followed at most by the padding that makes a fragment's length even.
  const end = [2, 3, 4].map((k) => frame.length - k).find((at) => at > 0 && frame[at] === 0xff && frame[at + 1] === 0xd9);
  if (end === undefined) return new Uint8Array(frame);
  const copy = new Uint8Array(frame.length + 1);
  copy.set(frame.subarray(0, end));
  copy.set(frame.subarray(end), end + 1);
  return copy;
}

/** A frame of Deflated Image Frame Compression: raw DEFLATE of exactly `size` native bytes. */
function inflateFrame(frame: Uint8Array, size: number): Uint8Array {
  const errors = {
    tooLarge: () => new CodecError(`the deflated frame inflates to more than the ${size} bytes a frame holds`),
    truncated: () => new CodecError('the deflated frame is truncated'),
    corrupt: () => new CodecError('the deflated frame is corrupt'),
  };
  const bytes = inflateRawCapped(frame, size, errors);
  if (bytes.length !== size) throw new CodecError(`the deflated frame inflates to ${bytes.length} bytes, not the ${size} a frame holds`);
  return bytes;
}

/** The sample precision a JPEG frame's start-of-frame marker states (8 or 12 for the DCT processes), or null where none is found. */
export function jpegPrecision(frame: Uint8Array): number | null {
  if (frame[0] !== 0xff || frame[1] !== 0xd8) return null;
  for (let at = 2; at + 4 < frame.length; ) {
    if (frame[at] !== 0xff) return null;
    const marker = frame[at + 1]!;
    if (marker === 0xff) {
      at++; // fill
      continue;
    }
    // SOF0..SOF15, but DHT (C4), JPG (C8) and DAC (CC).
    if (marker >= 0xc0 && marker <= 0xcf && marker !== 0xc4 && marker !== 0xc8 && marker !== 0xcc) return frame[at + 4] ?? null;
    if (marker === 0xda) return null; // the scan began without a frame header
    at += 2 + ((frame[at + 2]! << 8) | frame[at + 3]!);
  }
  return null;
}

/** Decodes one encapsulated frame. */
export function decodeFrame(codec: Exclude<Codec, 'native'>, frame: Uint8Array, f: FrameFormat, modules: CodecModules): DecodedFrame {
  const bytesPerSample = f.bitsAllocated / 8;
  const pixels = f.rows * f.columns;
  switch (codec) {
    case 'deflate':
      return { bytes: inflateFrame(frame, pixels * bytesPerSample), lossy: false };
    case 'rle':
      try {
        return { bytes: decodeRle(frame, pixels, bytesPerSample), lossy: false };
      } catch (err) {
        throw new CodecError(`the RLE frame could not be decoded (${(err as Error).message})`);
      }
    case 'jpeg-lossless': {
      let out: Uint8Array | Uint16Array;
      try {
        // A copy of its own (a Node Buffer's slice would still share the whole file's memory).
        const copy = byteBeforeEnd(frame);
        out = new JpegLosslessDecoder().decode(copy.buffer, 0, copy.byteLength, f.bitsStored > 8 ? 2 : 1);
      } catch (err) {
        throw new CodecError(`the JPEG lossless frame could not be decoded (${(err as Error).message})`);
      }
      if (out.length !== pixels) throw new CodecError(`the JPEG lossless frame decoded to ${out.length} samples, not ${pixels}`);
      const bytes = new Uint8Array(out.buffer, out.byteOffset, out.byteLength);
      return { bytes: widen(bytes.slice(), out.BYTES_PER_ELEMENT, bytesPerSample), lossy: false };
    }
    case 'jpeg': {
      // The decoder is libjpeg-turbo's 8-bit build, which fails on 12-bit frames without saying why.
      if ((jpegPrecision(frame) ?? 8) > 8)
        throw new CodecError('12-bit JPEG (extended process) frames are not supported; decompress the study first');
      const { bytes, decoder, bits } = runWasm(modules.jpeg, frame, f, 'JPEG');
      decoder.delete?.();
      if (bits > 8) throw new CodecError('12-bit JPEG (extended process) frames are not supported; decompress the study first');
      return { bytes, lossy: true };
    }
    case 'jpeg-ls': {
      const { bytes, decoder } = runWasm(modules.jpegLs, frame, f, 'JPEG-LS');
      const near = decoder.getNearLossless?.() ?? 0;
      decoder.delete?.();
      return { bytes, lossy: near > 0 };
    }
    case 'j2k':
    case 'htj2k': {
      const { bytes, decoder } = runWasm(codec === 'j2k' ? modules.j2k : modules.htj2k, frame, f, codec === 'j2k' ? 'JPEG 2000' : 'HTJ2K');
      const reversible = decoder.getIsReversible?.() ?? false;
      decoder.delete?.();
      return { bytes, lossy: !reversible };
    }
  }
}
