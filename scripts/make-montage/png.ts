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

function paeth(a: number, b: number, c: number): number {
  const p = a + b - c;
  const pa = Math.abs(p - a);
  const pb = Math.abs(p - b);
  const pc = Math.abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/** Writes filter `f` of row `cur` (previous row `prev`) into `out` after its type byte; returns the cost. */
function applyFilter(f: number, cur: Uint8Array, prev: Uint8Array, bpp: number, out: Uint8Array): number {
  const n = cur.length;
  out[0] = f;
  let sum = 0;
  // One loop per filter keeps the inner loops branch-free; cost is libpng's sum of |signed byte|.
  if (f === 0) {
    for (let i = 0; i < n; i++) {
      const b = cur[i]!;
      out[i + 1] = b;
      sum += b < 128 ? b : 256 - b;
    }
  } else if (f === 1) {
    for (let i = 0; i < n; i++) {
      const b = (cur[i]! - (i >= bpp ? cur[i - bpp]! : 0)) & 0xff;
      out[i + 1] = b;
      sum += b < 128 ? b : 256 - b;
    }
  } else if (f === 2) {
    for (let i = 0; i < n; i++) {
      const b = (cur[i]! - prev[i]!) & 0xff;
      out[i + 1] = b;
      sum += b < 128 ? b : 256 - b;
    }
  } else if (f === 3) {
    for (let i = 0; i < n; i++) {
      const b = (cur[i]! - (((i >= bpp ? cur[i - bpp]! : 0) + prev[i]!) >> 1)) & 0xff;
      out[i + 1] = b;
      sum += b < 128 ? b : 256 - b;
    }
  } else {
    for (let i = 0; i < n; i++) {
      const a = i >= bpp ? cur[i - bpp]! : 0;
      const c = i >= bpp ? prev[i - bpp]! : 0;
      const b = (cur[i]! - paeth(a, prev[i]!, c)) & 0xff;
      out[i + 1] = b;
      sum += b < 128 ? b : 256 - b;
    }
  }
  return sum;
}

/** Tries the five PNG filters on a row and returns the filtered bytes with the smallest cost. */
function bestFilter(cur: Uint8Array, prev: Uint8Array, bpp: number, candidates: Uint8Array[]): Uint8Array {
  let best = 0;
  let bestSum = Infinity;
  for (let f = 0; f < 5; f++) {
    const sum = applyFilter(f, cur, prev, bpp, candidates[f]!);
    if (sum < bestSum) {
      bestSum = sum;
      best = f;
    }
  }
  return candidates[best]!;
}

/**
 * Encodes an image as PNG. zlib level 6 by default: measured on the samples, level 9 makes pages
 * only 0.4 to 2 % smaller but takes 2 to 5 times longer (its long match chains stall on air).
 */
export async function encodePng(source: PngSource, level = 6): Promise<Buffer> {
  const { width, height, channels } = source;
  const stride = width * channels;
  const header = Buffer.alloc(13);
  header.writeUInt32BE(width, 0);
  header.writeUInt32BE(height, 4);
  header[8] = 8;
  header[9] = channels === 1 ? 0 : 2;
  const deflate = createDeflate({ level, memLevel: 9, strategy: constants.Z_DEFAULT_STRATEGY, chunkSize: 1 << 20 });
  const parts: Buffer[] = [];
  deflate.on('data', (data: Buffer) => parts.push(data));
  const done = new Promise<void>((resolve, reject) => {
    deflate.on('end', resolve);
    deflate.on('error', reject);
  });
  let prev = new Uint8Array(stride);
  let cur = new Uint8Array(stride);
  const candidates = Array.from({ length: 5 }, () => new Uint8Array(stride + 1));
  let pending: Buffer[] = [];
  let pendingBytes = 0;
  for (let y = 0; y < height; y++) {
    source.row(y, cur);
    pending.push(Buffer.from(bestFilter(cur, prev, channels, candidates)));
    pendingBytes += stride + 1;
    if (pendingBytes >= 1 << 20 || y === height - 1) {
      const batch = Buffer.concat(pending);
      pending = [];
      pendingBytes = 0;
      if (!deflate.write(batch)) await new Promise((r) => deflate.once('drain', r));
    }
    [prev, cur] = [cur, prev];
  }
  deflate.end();
  await done;
  const idat = Buffer.concat(parts);
  const idatChunks: Buffer[] = [];
  const maxChunk = 1 << 24;
  for (let offset = 0; offset < idat.length || offset === 0; offset += maxChunk) {
    idatChunks.push(chunk('IDAT', idat.subarray(offset, offset + maxChunk)));
    if (idat.length === 0) break;
  }
  return Buffer.concat([SIGNATURE, chunk('IHDR', header), ...idatChunks, chunk('IEND', new Uint8Array(0))]);
}
