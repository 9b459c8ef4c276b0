import { crc32, createDeflate, constants } from 'node:zlib';

/**
 * A minimal streaming PNG encoder (8-bit gray or 8-bit RGB, no interlace) over node:zlib.
 *
 * Why not pngjs' packer: it filters the whole image into one buffer before deflating it, which for
 * a 16-bit CT page costs four more bytes per voxel of memory; rows here are filtered and deflated
 * one at a time, so a page costs only its compressed size. Only IHDR, IDAT and IEND are written:
 * no text, time, gamma or EXIF chunk can carry anything out of the converter.
 */
export interface PngSource {
  width: number;
  height: number;
  channels: 1 | 3;
  /** Fills `out` (width × channels bytes) with row y, top to bottom. */
  row(y: number, out: Uint8Array): void;
}

const SIGNATURE = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);

function chunk(type: string, data: Uint8Array): Buffer {
  const out = Buffer.alloc(12 + data.length);
  out.writeUInt32BE(data.length, 0);
  out.write(type, 4, 'ascii');
  out.set(data, 8);
  out.writeUInt32BE(crc32(out.subarray(4, 8 + data.length)), 8 + data.length);
  return out;
}

/** A chunk as [length and type, data, CRC] without copying the data. */
function chunkPieces(type: string, data: Uint8Array): Uint8Array[] {
  const head = Buffer.alloc(8);
  head.writeUInt32BE(data.length, 0);
  head.write(type, 4, 'ascii');
  const crc = Buffer.alloc(4);
  crc.writeUInt32BE(crc32(data, crc32(head.subarray(4, 8))), 0);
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
 * use Z_FILTERED for the same reason); the two-channel 16-bit pages compress best with the default.
 */
export async function encodePng(source: PngSource, level = 4, strategy: number = source.channels === 1 ? constants.Z_RLE : constants.Z_DEFAULT_STRATEGY): Promise<Buffer> {
  const { width, height, channels } = source;
  const stride = width * channels;
  const header = Buffer.alloc(13);
  header.writeUInt32BE(width, 0);
  header.writeUInt32BE(height, 4);
  header[8] = 8;
  header[9] = channels === 1 ? 0 : 2;
  const deflate = createDeflate({ level, memLevel: 9, strategy, chunkSize: 1 << 20 });
  const parts: Buffer[] = [];
  deflate.on('data', (data: Buffer) => parts.push(data));
  const done = new Promise<void>((resolve, reject) => {
    deflate.on('end', resolve);
    deflate.on('error', reject);
  });
  let prev = new Uint8Array(stride);
  let cur = new Uint8Array(stride);
  const rowsPerBatch = Math.max(1, Math.floor((1 << 20) / (stride + 1)));
  let batch = Buffer.allocUnsafe(rowsPerBatch * (stride + 1));
  let used = 0;
  for (let y = 0; y < height; y++) {
    source.row(y, cur);
    applyFilter(chooseFilter(cur, prev, channels), cur, prev, channels, batch.subarray(used, used + stride + 1));
    used += stride + 1;
    if (used === batch.length || y === height - 1) {
      // zlib deflates on the thread pool while the next rows are filtered here; waiting once a
      // few batches are queued bounds the memory.
      deflate.write(batch.subarray(0, used));
      batch = Buffer.allocUnsafe(batch.length);
      used = 0;
      if (deflate.writableLength > 4 << 20) await new Promise((r) => deflate.once('drain', r));
    }
    [prev, cur] = [cur, prev];
  }
  deflate.end();
  await done;
  // Each deflate output part becomes one IDAT chunk; the file is assembled with a single copy.
  const pieces: Uint8Array[] = [SIGNATURE, chunk('IHDR', header)];
  for (const part of parts) pieces.push(...chunkPieces('IDAT', part));
  pieces.push(chunk('IEND', new Uint8Array(0)));
  return Buffer.concat(pieces);
}
