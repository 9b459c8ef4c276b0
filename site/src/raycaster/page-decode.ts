/**
 * A montage page from its PNG bytes to the texels its slices have in the volume texture, and the
 * brick ranges of each slice: what a page worker does (page-worker.ts), and what runs in this
 * thread where no worker can start. Pure but for Web Crypto and DecompressionStream, which the
 * browser's workers and Node both have.
 *
 * Why not a PNG library (fast-png, pngjs) or the browser's createImageBitmap: those give the whole
 * page as RGBA (or RGB) pixels, four (three) bytes a voxel held beside the slices cut from them,
 * and the libraries inflate in JavaScript. Here the browser's own zlib (DecompressionStream) inflates,
 * rows are unfiltered as they stream, and each row goes straight into its slices' texels: the page's
 * memory is its PNG, two rows and its texels. The pages are the converter's own (converter/png.ts:
 * 8-bit gray or RGB, no interlace), so the five row filters are all there is to undo.
 */
import { sha256Hex } from '../../../contracts/digest';
import type { PageInfo } from '../../../contracts/montage';
import { sliceRanges } from './occupancy';

/** What a page is decoded with: its bytes and where its slices go. */
export interface PageJob {
  bytes: Uint8Array;
  page: Pick<PageInfo, 'file' | 'sha256' | 'firstSlice' | 'sliceCount' | 'columns' | 'width' | 'height'>;
  /** Slice width and height in voxels. */
  nx: number;
  ny: number;
  /** 16-bit codes (R high byte, G low; a grey montage's or a segmentation's) rather than 8-bit. */
  sixteen: boolean;
  /** The bricks' side for the ranges; 0 for none (a segmentation's pages). */
  brickSize: number;
}

/** A decoded page: its slices' texels as the volume texture holds them, and their brick ranges. */
export interface DecodedPage {
  firstSlice: number;
  sliceCount: number;
  /** sliceCount slices of ny rows of nx voxels: [high, low] byte pairs (16-bit) or one byte a voxel. */
  texels: Uint8Array;
  /** Per slice, per (x, y) brick (occupancy.ts sliceRanges), slice after slice; empty when none were asked for. */
  rangeMin: Uint16Array;
  rangeMax: Uint16Array;
  /** Milliseconds the checksum and decoding took (where they ran). */
  decodeMs: number;
}

/** A montage page that did not arrive intact. */
export class PageIntegrityError extends Error {
  override name = 'PageIntegrityError';
}

const SIGNATURE = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];

/** The header and the concatenated IDAT data of a PNG, or why it is not one this viewer reads. */
function parsePng(bytes: Uint8Array, file: string): { width: number; height: number; channels: 1 | 3; data: Uint8Array[] } {
  const bad = (why: string) => new PageIntegrityError(`page ${file} is not a montage page (${why})`);
  if (bytes.length < 33 || SIGNATURE.some((b, i) => bytes[i] !== b)) throw bad('no PNG signature');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let width = 0;
  let height = 0;
  let channels: 1 | 3 = 1;
  const data: Uint8Array[] = [];
  for (let at = 8; at + 8 <= bytes.length; ) {
    const length = view.getUint32(at);
    const type = String.fromCharCode(bytes[at + 4]!, bytes[at + 5]!, bytes[at + 6]!, bytes[at + 7]!);
    const body = bytes.subarray(at + 8, at + 8 + length);
    if (body.length !== length) throw bad('a chunk runs past the end');
    if (type === 'IHDR') {
      width = view.getUint32(at + 8);
      height = view.getUint32(at + 12);
      const [depth, colour, , , interlace] = body.subarray(8, 13);
      if (depth !== 8 || (colour !== 0 && colour !== 2) || interlace !== 0) throw bad('not 8-bit gray or RGB without interlace');
      channels = colour === 0 ? 1 : 3;
    } else if (type === 'IDAT') data.push(body);
    else if (type === 'IEND') break;
    at += 12 + length;
  }
  if (!width || !height || data.length === 0) throw bad('no image data');
  return { width, height, channels, data };
}

/** Undoes row filter `type` of `row` (bpp bytes a pixel) in place, against the row above (`prev`, zeros for the first). */
function unfilter(type: number, row: Uint8Array, prev: Uint8Array, bpp: number): void {
  const n = row.length;
  switch (type) {
    case 0:
      return;
    case 1:
      for (let i = bpp; i < n; i++) row[i] = row[i]! + row[i - bpp]!;
      return;
    case 2:
      for (let i = 0; i < n; i++) row[i] = row[i]! + prev[i]!;
      return;
    case 3:
      for (let i = 0; i < bpp; i++) row[i] = row[i]! + (prev[i]! >> 1);
      for (let i = bpp; i < n; i++) row[i] = row[i]! + ((row[i - bpp]! + prev[i]!) >> 1);
      return;
    case 4:
      for (let i = 0; i < bpp; i++) row[i] = row[i]! + prev[i]!;
      for (let i = bpp; i < n; i++) {
        const a = row[i - bpp]!;
        const b = prev[i]!;
        const c = prev[i - bpp]!;
        const pa = Math.abs(b - c);
        const pb = Math.abs(a - c);
        const pc = Math.abs(a + b - 2 * c);
        row[i] = row[i]! + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
      }
      return;
    default:
      throw new Error(`row filter ${type}`);
  }
}

/** Calls `onRow(y, pixels)` for each row of the image, top to bottom, as the IDAT stream inflates. */
async function forEachRow(png: ReturnType<typeof parsePng>, file: string, onRow: (y: number, pixels: Uint8Array) => void): Promise<void> {
  const stride = png.width * png.channels;
  let row = new Uint8Array(stride + 1);
  let prev = new Uint8Array(stride + 1);
  let filled = 0;
  let y = 0;
  const damaged = () => new PageIntegrityError(`page ${file} is damaged (its image data does not inflate to its rows)`);
  const reader = new Blob(png.data as BlobPart[]).stream().pipeThrough(new DecompressionStream('deflate')).getReader();
  try {
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      for (let at = 0; at < value.length; ) {
        const take = Math.min(stride + 1 - filled, value.length - at);
        row.set(value.subarray(at, at + take), filled);
        filled += take;
        at += take;
        if (filled < stride + 1) continue;
        if (y >= png.height) throw damaged();
        try {
          unfilter(row[0]!, row.subarray(1), prev.subarray(1), png.channels);
        } catch {
          throw damaged();
        }
        onRow(y++, row.subarray(1));
        [row, prev] = [prev, row];
        filled = 0;
      }
    }
  } catch (err) {
    if (err instanceof PageIntegrityError) throw err;
    throw damaged();
  } finally {
    reader.releaseLock();
  }
  if (y !== png.height || filled !== 0) throw damaged();
}

/**
 * Checks a page's SHA-256 against the manifest's, decodes it, and cuts its tiles into slices of
 * texels, with each slice's brick ranges. PageIntegrityError for a page that did not arrive intact.
 */
export async function decodePage(job: PageJob): Promise<DecodedPage> {
  const started = performance.now();
  const { bytes, page, nx, ny, sixteen, brickSize } = job;
  if ((await sha256Hex(bytes)) !== page.sha256)
    throw new PageIntegrityError(`page ${page.file} is damaged (its checksum does not match the manifest)`);
  const png = parsePng(bytes, page.file);
  const channels = sixteen ? 3 : 1;
  if (png.width !== page.width || png.height !== page.height || png.channels !== channels)
    throw new PageIntegrityError(`page ${page.file} is not the page its manifest describes`);
  const bpp = sixteen ? 2 : 1;
  const sliceBytes = nx * ny * bpp;
  const texels = new Uint8Array(page.sliceCount * sliceBytes);
  await forEachRow(png, page.file, (y, pixels) => {
    const band = Math.floor(y / ny);
    const base = (y - band * ny) * nx * bpp;
    for (let c = 0; c < page.columns; c++) {
      const k = band * page.columns + c;
      if (k >= page.sliceCount) break;
      const out = k * sliceBytes + base;
      const from = c * nx * channels;
      if (!sixteen) texels.set(pixels.subarray(from, from + nx), out);
      else for (let x = 0, s = from, o = out; x < nx; x++, s += 3, o += 2) (texels[o] = pixels[s]!), (texels[o + 1] = pixels[s + 1]!);
    }
  });
  const bricks = brickSize ? Math.ceil(nx / brickSize) * Math.ceil(ny / brickSize) : 0;
  const rangeMin = new Uint16Array(bricks * page.sliceCount);
  const rangeMax = new Uint16Array(bricks * page.sliceCount);
  for (let k = 0; brickSize && k < page.sliceCount; k++) {
    const slice = sliceRanges(nx, ny, brickSize, (y, out) => {
      const o = k * sliceBytes + y * nx * bpp;
      if (sixteen) for (let x = 0; x < nx; x++) out[x] = (texels[o + 2 * x]! << 8) | texels[o + 2 * x + 1]!;
      else out.set(texels.subarray(o, o + nx));
    });
    rangeMin.set(slice.min, k * bricks);
    rangeMax.set(slice.max, k * bricks);
  }
  return { firstSlice: page.firstSlice, sliceCount: page.sliceCount, texels, rangeMin, rangeMax, decodeMs: performance.now() - started };
}

/** The codes of a decoded page's slices, written into a volume's codes (x fastest) at their slices. */
export function texelsToCodes(
  decoded: Pick<DecodedPage, 'firstSlice' | 'texels'>,
  sixteen: boolean,
  codes: Uint8Array | Uint16Array,
  sliceVoxels: number,
): void {
  const base = decoded.firstSlice * sliceVoxels;
  const t = decoded.texels;
  if (!sixteen) codes.set(t, base);
  else for (let i = 0, n = t.length / 2; i < n; i++) codes[base + i] = (t[2 * i]! << 8) | t[2 * i + 1]!;
}
