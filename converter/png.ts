import { Deflate, Z_DEFAULT_STRATEGY, Z_FINISH, Z_FULL_FLUSH, Z_RLE } from 'pako';
import { concat } from './bytes';
import { adler32, crc32 } from './checksums';

/**
 * A minimal streaming PNG encoder (8-bit gray, 16-bit gray or 8-bit RGB, no interlace).
 *
 * Why not pngjs' packer: it filters the whole image into one buffer before deflating it, which for
 * a 16-bit CT page costs four more bytes per voxel of memory; rows here are filtered and deflated
 * a segment at a time, so a page costs its compressed size and a few segments. Only IHDR, IDAT
 * and IEND are written: no text, time, gamma or EXIF chunk can carry anything out of the converter.
 *
 * The page's zlib stream is made of independent segments (SEGMENT_BYTES of filtered rows each,
 * raw DEFLATE from a fresh state, ended by a full flush, as pigz does), so segments deflate in
 * parallel: on node:zlib's thread pool in the CLI (node/platform.ts), in a pool of workers in the
 * browser. Each segment's bytes depend only on its rows and the settings, and pako 3 (a port of
 * zlib 1.3) gives node:zlib's bytes for them, so the browser writes exactly the CLI's pages (a test
 * holds it to that). The dictionary restarting every 2 MiB costs the samples' pages under 0.1 %.
 */
export interface PngSource {
  width: number;
  height: number;
  channels: 1 | 3;
  /** Bits per sample: 8, or 16 for gray (two bytes a pixel, the high byte first, as PNG stores them). */
  depth?: 8 | 16;
  /** Fills `out` (width × bytes a pixel) with row y, top to bottom. */
  row(y: number, out: Uint8Array): void;
}

/** Bytes a pixel of a source: what PNG's filters step by. */
export function bytesPerPixel(source: Pick<PngSource, 'channels' | 'depth'>): number {
  return source.channels * ((source.depth ?? 8) / 8);
}

/** zlib's settings for a page's stream. */
export interface DeflateSettings {
  level: number;
  memLevel: number;
  strategy: 'rle' | 'default';
}

/** Deflates one segment: raw DEFLATE from a fresh state, ending with a full flush, or with the stream's end for the `last`. */
export type DeflateSegment = (bytes: Uint8Array, settings: DeflateSettings, last: boolean) => Promise<Uint8Array>;

/** Filtered rows per segment, about this many bytes (whole rows, so both sides cut at the same rows). */
export const SEGMENT_BYTES = 2 << 20;
/** Segments deflating at once at most (bounds the memory: each holds its rows until done). */
const SEGMENTS_IN_FLIGHT = 4;

/** pako's segment deflate, in this thread (the browser's worker pool runs it too). */
export const pakoSegment: DeflateSegment = async (bytes, { level, memLevel, strategy }, last) => {
  const parts: Uint8Array[] = [];
  const deflate = new Deflate({
    raw: true,
    level: level as 4,
    memLevel: memLevel as 9,
    strategy: strategy === 'rle' ? Z_RLE : Z_DEFAULT_STRATEGY,
    chunkSize: 1 << 20,
  });
  deflate.onData = (chunk) => void parts.push(chunk);
  deflate.push(bytes, last ? Z_FINISH : Z_FULL_FLUSH);
  if (deflate.err) throw new Error(`deflate failed: ${deflate.msg}`);
  return concat(parts);
};

/** The two bytes that open a zlib stream of these settings (RFC 1950 2.2: FLEVEL as zlib sets it). */
export function zlibHeader({ level, strategy }: DeflateSettings): Uint8Array {
  const cmf = 0x78;
  const flevel = strategy === 'rle' || level < 2 ? 0 : level < 6 ? 1 : level === 6 ? 2 : 3;
  let flg = flevel << 6;
  flg += 31 - ((cmf * 256 + flg) % 31);
  return Uint8Array.from([cmf, flg]);
}

const SIGNATURE = Uint8Array.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
/** IDAT chunks are cut at this size, whatever parts the deflater gave. */
const IDAT_BYTES = 1 << 20;

function typeBytes(type: string): Uint8Array {
  return Uint8Array.from(type, (c) => c.charCodeAt(0));
}

/** A chunk as [length and type, data, CRC] without copying the data. */
function chunkPieces(type: string, data: Uint8Array): Uint8Array[] {
  const head = new Uint8Array(8);
  const view = new DataView(head.buffer);
  view.setUint32(0, data.length);
  head.set(typeBytes(type), 4);
  const crc = new Uint8Array(4);
  new DataView(crc.buffer).setUint32(0, crc32(data, crc32(head.subarray(4, 8))));
  return [head, data, crc];
}

function paeth(a: number, b: number, c: number): number {
  const p = a + b - c;
  const pa = Math.abs(p - a);
  const pb = Math.abs(p - b);
  const pc = Math.abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/** Writes filter `f` of row `cur` (previous row `prev`) into `out` after its type byte. */
function applyFilter(f: number, cur: Uint8Array, prev: Uint8Array, bpp: number, out: Uint8Array): void {
  const n = cur.length;
  out[0] = f;
  // One loop per filter keeps the inner loops branch-free; Uint8Array stores wrap modulo 256.
  if (f === 0) out.set(cur, 1);
  else if (f === 1) for (let i = 0; i < n; i++) out[i + 1] = cur[i]! - (i >= bpp ? cur[i - bpp]! : 0);
  else if (f === 2) for (let i = 0; i < n; i++) out[i + 1] = cur[i]! - prev[i]!;
  else if (f === 3) for (let i = 0; i < n; i++) out[i + 1] = cur[i]! - (((i >= bpp ? cur[i - bpp]! : 0) + prev[i]!) >> 1);
  else for (let i = 0; i < n; i++) out[i + 1] = cur[i]! - paeth(i >= bpp ? cur[i - bpp]! : 0, prev[i]!, i >= bpp ? prev[i - bpp]! : 0);
}

/**
 * libpng's heuristic (smallest sum of |signed byte|), estimated on every SAMPLE-th byte: choosing
 * costs 5/SAMPLE of a pass instead of five passes; on the samples the pages grow by 0.05 to 0.3 %.
 */
const SAMPLE = 8;
function chooseFilter(cur: Uint8Array, prev: Uint8Array, bpp: number): number {
  const n = cur.length;
  let best = 0;
  let bestSum = Infinity;
  for (let f = 0; f < 5; f++) {
    let sum = 0;
    for (let i = 0; i < n; i += SAMPLE) {
      const a = i >= bpp ? cur[i - bpp]! : 0;
      const b = prev[i]!;
      const p = f === 0 ? 0 : f === 1 ? a : f === 2 ? b : f === 3 ? (a + b) >> 1 : paeth(a, b, i >= bpp ? prev[i - bpp]! : 0);
      const v = (cur[i]! - p) & 0xff;
      sum += v < 128 ? v : 256 - v;
    }
    if (sum < bestSum) {
      bestSum = sum;
      best = f;
      if (sum === 0) break; // cannot do better (the background rows of a montage stop here)
    }
  }
  return best;
}

/**
 * Encodes an image as PNG. zlib level 4 by default, measured on the samples in one run: pages 1 %
 * larger than level 6 and 1.5 % larger than level 9, in half the time of level 6 and a fifth of
 * level 9 (their long match chains stall on the air around a head). Gray pages use Z_RLE: on
 * filtered gray rows it beats the default strategy by 4 to 6 % and runs faster (libpng and Pillow
 * use Z_FILTERED for the same reason); the 16-bit pages (two bytes a pixel) compress best with the default.
 */
export async function encodePng(source: PngSource, deflate: DeflateSegment = pakoSegment, level = 4): Promise<Uint8Array> {
  const { width, height, channels } = source;
  const depth = source.depth ?? 8;
  if (depth === 16 && channels !== 1) throw new Error('16-bit samples are written for gray only');
  const bpp = bytesPerPixel(source);
  const stride = width * bpp;
  const header = new Uint8Array(13);
  const view = new DataView(header.buffer);
  view.setUint32(0, width);
  view.setUint32(4, height);
  header[8] = depth;
  header[9] = channels === 1 ? 0 : 2;
  const settings: DeflateSettings = { level, memLevel: 9, strategy: bpp === 1 ? 'rle' : 'default' };
  let prev = new Uint8Array(stride);
  let cur = new Uint8Array(stride);
  const rowsPerSegment = Math.max(1, Math.floor(SEGMENT_BYTES / (stride + 1)));
  let segment = new Uint8Array(Math.min(height, rowsPerSegment) * (stride + 1));
  let used = 0;
  let adler = 1;
  const segments: Array<Promise<Uint8Array>> = [];
  let waited = 0;
  for (let y = 0; y < height; y++) {
    source.row(y, cur);
    applyFilter(chooseFilter(cur, prev, bpp), cur, prev, bpp, segment.subarray(used, used + stride + 1));
    used += stride + 1;
    if (used === segment.length || y === height - 1) {
      const rows = segment.subarray(0, used);
      adler = adler32(rows, adler);
      const deflated = deflate(rows, settings, y === height - 1);
      // Awaited in order below; a failure meanwhile is not an unhandled rejection.
      deflated.catch(() => undefined);
      segments.push(deflated);
      // The deflater may keep (or move) the segment's buffer: each segment gets a buffer of its own.
      segment = new Uint8Array(Math.min(height - y - 1, rowsPerSegment) * (stride + 1));
      used = 0;
      if (segments.length - waited > SEGMENTS_IN_FLIGHT) await segments[waited++];
    }
    [prev, cur] = [cur, prev];
  }
  const trailer = new Uint8Array(4);
  new DataView(trailer.buffer).setUint32(0, adler);
  const stream = concat([zlibHeader(settings), ...(await Promise.all(segments)), trailer]);
  const pieces: Uint8Array[] = [SIGNATURE, ...chunkPieces('IHDR', header)];
  for (let o = 0; o < stream.length; o += IDAT_BYTES) pieces.push(...chunkPieces('IDAT', stream.subarray(o, o + IDAT_BYTES)));
  pieces.push(...chunkPieces('IEND', new Uint8Array(0)));
  return concat(pieces);
}
