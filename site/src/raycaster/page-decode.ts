/**
 * A montage page from its PNG bytes to the codes of its slices, ready to upload, and the brick
 * ranges of each slice: what a page worker does (page-worker.ts), and what runs in this
 * thread where no worker can start. Pure but for Web Crypto and WebAssembly (or DecompressionStream
 * without it), which the browser's workers and Node all have.
 *
 * Why not a PNG library (fast-png, pngjs) or the browser's createImageBitmap: those give the whole
 * page as RGBA (or RGB) pixels, four (three) bytes a voxel held beside the slices cut from them,
 * and the libraries inflate in JavaScript. Here a small WebAssembly inflater (inflate.ts: as fast as
 * the browser's own zlib, and allocating nothing) inflates, rows are unfiltered as they stream, and
 * each row goes straight into its slices' codes: the page's memory is its PNG, two rows and its
 * codes, or where they go on band by band as they are decoded (a BandSink), a band of them. The pages are the converter's own (converter/png.ts:
 * 8-bit gray, 16-bit gray or 8-bit RGB, no interlace), so the five row filters are all there is to
 * undo; an RGB page's third channel (always 0: 16-bit codes split over R and G, as montages were
 * converted before and segmentations still are) is never unfiltered, since each channel's bytes
 * are filtered on their own. Measured on a 4096² page of a 16-bit CT (Chromium, this machine): the browser's own
 * decode (createImageBitmap, then getImageData for the bytes) 380 ms, inflating here 200 ms and
 * unfiltering 110 ms.
 *
 * A 16-bit gray page's rows (the large CTs) then go through a small WebAssembly kernel
 * (page-rows.wat, SIMD: the Up filter, the byte swap and the brick ranges 8 or 16 lanes at a
 * time) instead of JavaScript, where the browser has WebAssembly SIMD. Measured on a 4096² page
 * of the 512×512×1024 CT in Chromium (median of 7, this machine, nothing else running): the
 * page's decode 246–252 ms in JavaScript, 172–187 ms with the kernel a row at a time, 125–145 ms
 * with it gathering a band of tiles (consecutive slices) for one copy, of which inflating is about
 * 95 ms; the brick ranges cost 60–80 ms in JavaScript and about 20 ms in the kernel.
 */
import { sha256Hex } from '../../../contracts/digest';
import type { PageInfo } from '../../../contracts/montage';
import { foldSliceRows, layerSpan, rowRanges, sliceRows, type BrickLayers } from './occupancy';
import { canInflate, inflateRows } from './inflate';
import { rowKernel } from './page-rows';

/**
 * How a page's pixels hold its codes: one gray byte, one 16-bit gray sample (high byte first), or
 * 16 bits split as R high and G low (B 0).
 */
export type PageLayout = 'gray8' | 'gray16' | 'rg-high-low';

/** The layout of the pages of a montage or segmentation with this encoding. */
export function pageLayout(encoding: { kind: string; channels?: string }): PageLayout {
  if (encoding.kind !== 'gray16' && encoding.kind !== 'label16') return 'gray8';
  return encoding.channels === 'gray-16bit' ? 'gray16' : 'rg-high-low';
}

/** Bytes a pixel of each layout. */
const PIXEL_BYTES: Record<PageLayout, 1 | 2 | 3> = { gray8: 1, gray16: 2, 'rg-high-low': 3 };

/** What a page is decoded with: its bytes and where its slices go. */
export interface PageJob {
  bytes: Uint8Array;
  page: Pick<PageInfo, 'file' | 'sha256' | 'firstSlice' | 'sliceCount' | 'columns' | 'width' | 'height'>;
  /** Slice width and height in voxels. */
  nx: number;
  ny: number;
  /** The volume's depth in slices (which layers of bricks the page's slices reach). */
  nz: number;
  /** How its pixels hold the codes (pageLayout of the manifest's encoding). */
  layout: PageLayout;
  /** The bricks' side for the ranges; 0 for none (a segmentation's pages). */
  brickSize: number;
  /** A buffer to decode the codes and ranges into, where it is large enough (an earlier page's, reused). */
  spare?: ArrayBuffer;
}

/** Slices of a page, consecutive, as they are decoded: a band of its tiles (one row of them). */
export interface SliceBand {
  firstSlice: number;
  sliceCount: number;
  /** sliceCount slices of ny rows of nx codes, x fastest. */
  codes: Uint8Array | Uint16Array;
}

/**
 * Takes each band of a page's slices as soon as it is decoded (a view, valid until the sink
 * returns or its promise settles; the page's decoding waits for it), so no page-sized buffer holds
 * the codes: decodePage's page then has none.
 */
export type BandSink = (band: SliceBand) => void | Promise<void>;

/** A decoded page: its slices' codes (uploaded as they are: gl/textures.ts uploadCodes), and their brick ranges. */
export interface DecodedPage {
  firstSlice: number;
  sliceCount: number;
  /** sliceCount slices of ny rows of nx codes, x fastest; none where they went to a BandSink. */
  codes: Uint8Array | Uint16Array;
  /**
   * The brick ranges of the layers of bricks its slices reach (occupancy.ts foldLayers puts them
   * in the volume's), in the same buffer as the codes after them, so a page's ranges are no
   * allocation of their own; empty when none were asked for.
   */
  ranges: BrickLayers;
  /** Milliseconds the checksum and decoding took (where they ran). */
  decodeMs: number;
  /** The page's PNG bytes, given back (their buffer can take the next page). */
  bytes: Uint8Array;
}

/** A montage page that did not arrive intact. */
export class PageIntegrityError extends Error {
  override name = 'PageIntegrityError';
}

const SIGNATURE = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];

/** The header and the concatenated IDAT data of a PNG, or why it is not one this viewer reads. */
function parsePng(bytes: Uint8Array, file: string): { width: number; height: number; layout: PageLayout; data: Uint8Array[] } {
  const bad = (why: string) => new PageIntegrityError(`page ${file} is not a montage page (${why})`);
  if (bytes.length < 33 || SIGNATURE.some((b, i) => bytes[i] !== b)) throw bad('no PNG signature');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let width = 0;
  let height = 0;
  let layout: PageLayout = 'gray8';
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
      const known = (depth === 8 && (colour === 0 || colour === 2)) || (depth === 16 && colour === 0);
      if (!known || interlace !== 0) throw bad('not 8-bit gray, 16-bit gray or 8-bit RGB without interlace');
      layout = colour === 2 ? 'rg-high-low' : depth === 16 ? 'gray16' : 'gray8';
    } else if (type === 'IDAT') data.push(body);
    else if (type === 'IEND') break;
    at += 12 + length;
  }
  if (!width || !height || data.length === 0) throw bad('no image data');
  return { width, height, layout, data };
}

/**
 * Undoes row filter `type` of `row` in place, against the row above (`prev`, zeros for the first):
 * `bpp` bytes a pixel, of which the first `used` are wanted (PNG filters each channel's bytes on
 * their own, so the others are left as they are).
 */
function unfilter(type: number, row: Uint8Array, prev: Uint8Array, bpp: number, used: number): void {
  const n = row.length;
  const two = used > 1;
  switch (type) {
    case 0:
      return;
    case 1:
      for (let i = bpp; i < n; i += bpp) {
        row[i] = row[i]! + row[i - bpp]!;
        if (two) row[i + 1] = row[i + 1]! + row[i + 1 - bpp]!;
      }
      return;
    case 2:
      for (let i = 0; i < n; i += bpp) {
        row[i] = row[i]! + prev[i]!;
        if (two) row[i + 1] = row[i + 1]! + prev[i + 1]!;
      }
      return;
    case 3:
      for (let c = 0; c < used; c++) row[c] = row[c]! + (prev[c]! >> 1);
      for (let i = bpp; i < n; i += bpp) {
        row[i] = row[i]! + ((row[i - bpp]! + prev[i]!) >> 1);
        if (two) row[i + 1] = row[i + 1]! + ((row[i + 1 - bpp]! + prev[i + 1]!) >> 1);
      }
      return;
    case 4:
      for (let c = 0; c < used; c++) row[c] = row[c]! + prev[c]!;
      for (let i = bpp; i < n; i += bpp) {
        row[i] = row[i]! + paeth(row[i - bpp]!, prev[i]!, prev[i - bpp]!);
        if (two) row[i + 1] = row[i + 1]! + paeth(row[i + 1 - bpp]!, prev[i + 1]!, prev[i + 1 - bpp]!);
      }
      return;
    default:
      throw new Error(`row filter ${type}`);
  }
}

/** PNG's Paeth predictor of a byte from its left (a), upper (b) and upper-left (c) neighbours. */
function paeth(a: number, b: number, c: number): number {
  const pa = Math.abs(b - c);
  const pb = Math.abs(a - c);
  const pc = Math.abs(a + b - 2 * c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/**
 * Calls `onRow(y, filter, data, prev)` for each row of the image, top to bottom, as the IDAT
 * stream inflates: the row's filter type, its pixels' bytes still filtered, and the row before it
 * as the callback left it (it unfilters in place). The two row buffers are `rows` (stride + 1
 * bytes each) where given. A callback that throws marks the page damaged; one that returns a
 * promise holds the stream until it settles (and a rejection is the page's error as it is).
 *
 * The stream inflates in the WebAssembly inflater (inflate.ts says why), or where the browser has
 * no WebAssembly (`wasm` false: as the page's other kernels), in its own zlib (DecompressionStream).
 */
async function forEachRow(
  png: ReturnType<typeof parsePng>,
  file: string,
  onRow: (y: number, filter: number, data: Uint8Array, prev: Uint8Array) => void | Promise<void>,
  rows?: [Uint8Array, Uint8Array],
  wasm = true,
): Promise<void> {
  const stride = png.width * PIXEL_BYTES[png.layout];
  let [row, prev] = rows ?? [new Uint8Array(stride + 1), new Uint8Array(stride + 1)];
  let y = 0;
  const damaged = () => new PageIntegrityError(`page ${file} is damaged (its image data does not inflate to its rows)`);
  // Why a callback's promise failed, passed on as it is rather than as damage.
  let failed: { error: unknown } | null = null;
  const failure = (err: unknown) => {
    if (failed) return failed.error;
    return err instanceof PageIntegrityError ? err : damaged();
  };
  // A row is whole in `row`: handed on, and the next one fills the other buffer.
  const whole = (): void | Promise<void> => {
    if (y >= png.height) throw damaged();
    let wait: void | Promise<void>;
    try {
      wait = onRow(y++, row[0]!, row.subarray(1), prev.subarray(1));
    } catch {
      throw damaged();
    }
    [row, prev] = [prev, row];
    return wait?.catch((error: unknown) => {
      failed = { error };
      throw error;
    });
  };
  if (wasm && canInflate()) {
    // The zlib stream's two-byte header is checked here and the rest inflated raw: its Adler-32
    // trailer goes unchecked, since the page's SHA-256 was.
    const first = png.data[0]!;
    const header = first.length >= 2 ? (first[0]! << 8) | first[1]! : 0;
    if ((header & 0x0f00) !== 0x0800 || header >> 12 > 7 || header % 31 !== 0 || header & 0x20) throw damaged();
    try {
      await inflateRows([first.subarray(2), ...png.data.slice(1)], stride + 1, (bytes) => (row.set(bytes), whole()));
    } catch (err) {
      throw failure(err);
    }
  } else
    try {
      await inflateStreamed(png.data, stride + 1, row, async () => (await whole(), row));
    } catch (err) {
      throw failure(err);
    }
  if (y !== png.height) throw damaged();
}

/**
 * The IDAT stream through the browser's DecompressionStream, a row of `rowBytes` at a time into
 * `row`; `whole` takes each row and gives the buffer for the next. Throws what fails (the caller
 * says what it means).
 */
async function inflateStreamed(data: Uint8Array[], rowBytes: number, row: Uint8Array, whole: () => Promise<Uint8Array>): Promise<void> {
  let filled = 0;
  // The IDAT chunks go in as views of the page's bytes (no copy of them, as a Blob would make).
  const inflate = new DecompressionStream('deflate');
  const writer = inflate.writable.getWriter();
  const written = (async () => {
    for (const part of data) await writer.write(part as Uint8Array<ArrayBuffer>);
    await writer.close();
  })().catch(() => undefined);
  const reader = inflate.readable.getReader();
  try {
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      for (let at = 0; at < value.length; ) {
        const take = Math.min(rowBytes - filled, value.length - at);
        row.set(value.subarray(at, at + take), filled);
        filled += take;
        at += take;
        if (filled < rowBytes) continue;
        row = await whole();
        filled = 0;
      }
    }
  } finally {
    await reader.cancel().catch(() => undefined);
    await written;
  }
  if (filled !== 0) throw new Error('the stream ends inside a row');
}

/**
 * Checks a page's SHA-256 against the manifest's, decodes it, and cuts its tiles into slices of
 * codes, with the ranges of the bricks they reach. PageIntegrityError for a page that did not arrive
 * intact. `kernels` false decodes as a browser without WebAssembly does (JavaScript, DecompressionStream).
 * With a `sink`, each band of slices goes to it as it is decoded, and the page holds no codes.
 */
export async function decodePage(job: PageJob, kernels = true, sink?: BandSink): Promise<DecodedPage> {
  const started = performance.now();
  const { bytes, page, nx, ny, layout, brickSize } = job;
  const sixteen = layout !== 'gray8';
  const bpp = PIXEL_BYTES[layout];
  if ((await sha256Hex(bytes)) !== page.sha256)
    throw new PageIntegrityError(`page ${page.file} is damaged (its checksum does not match the manifest)`);
  const png = parsePng(bytes, page.file);
  if (png.width !== page.width || png.height !== page.height || png.layout !== layout)
    throw new PageIntegrityError(`page ${page.file} is not the page its manifest describes`);
  const plane = nx * ny;
  const kernel = layout === 'gray16' && kernels;
  // The codes (the page's, or with a sink the band's being read, unless the kernel holds that),
  // then the ranges of the bricks' layers the slices reach: one buffer, reused page after page.
  const voxels = !sink ? page.sliceCount * plane : kernel ? 0 : page.columns * plane;
  const codeBytes = voxels * (sixteen ? 2 : 1);
  const rangesAt = codeBytes + (codeBytes & 1);
  const cx = brickSize ? Math.ceil(nx / brickSize) : 0;
  const span = brickSize ? layerSpan(page.firstSlice, page.sliceCount, job.nz, brickSize) : { first: 0, count: 0 };
  const layerBricks = cx * (brickSize ? Math.ceil(ny / brickSize) : 0);
  const bricks = span.count * layerBricks;
  // Room for as many layers as any page of this many slices reaches, so pages' buffers fit each other.
  const needed = rangesAt + 4 * layerBricks * (brickSize ? Math.ceil(page.sliceCount / brickSize) + 2 : 0);
  const buffer = job.spare && job.spare.byteLength >= needed ? job.spare : new ArrayBuffer(needed);
  const codes = sixteen ? new Uint16Array(buffer, 0, voxels) : new Uint8Array(buffer, 0, voxels);
  const ranges: BrickLayers = {
    first: span.first,
    min: new Uint16Array(buffer, rangesAt, bricks).fill(65535),
    max: new Uint16Array(buffer, rangesAt + 2 * bricks, bricks).fill(0),
  };
  // Slice z's rows' ranges into the layers, once its band (a row of tiles) is whole.
  const fold = (rows: { min: Uint16Array; max: Uint16Array }, slice: number) =>
    foldSliceRows(rows, [cx, ny], brickSize, page.firstSlice + slice, job.nz, ranges);
  // A band's first slice's place in `codes`: the page's slice, or with a sink the band's start.
  const at = (slice: number) => (sink ? slice % page.columns : slice) * plane;
  // A band to the sink; the time its promise takes (the sink's, not decoding) is not the page's.
  let waitedMs = 0;
  const hand = (first: number, tiles: number, bandCodes: Uint8Array | Uint16Array) => {
    const wait = tiles ? sink!({ firstSlice: page.firstSlice + first, sliceCount: tiles, codes: bandCodes }) : undefined;
    if (!wait) return;
    const since = performance.now();
    return wait.then(() => void (waitedMs += performance.now() - since));
  };
  const simd = kernel ? rowKernel(png.width * bpp, page.columns, [nx, ny], brickSize) : null;
  // Without the kernel, each tile's rows' ranges while its band is read (the kernel holds its own).
  const bandRows = brickSize && !simd ? Array.from({ length: page.columns }, () => sliceRows(nx, ny, brickSize)) : [];
  try {
    await forEachRow(
      png,
      page.file,
      (y, filter, data, prev) => {
        const band = Math.floor(y / ny);
        const inTile = y - band * ny;
        const tiles = Math.max(0, Math.min(page.columns, page.sliceCount - band * page.columns));
        const first = band * page.columns;
        const whole = inTile === ny - 1;
        if (simd) {
          if (!simd.row(filter, data, prev, inTile, tiles)) throw new Error(`row filter ${filter}`);
          if (!whole) return;
          // The band is whole: each slice's rows' ranges folded, and its slices' codes in one copy
          // (or, to a sink, handed on from the kernel's memory).
          if (brickSize) {
            const tileRows = cx * ny;
            for (let c = 0; c < tiles; c++)
              fold(
                { min: simd.mins.subarray(c * tileRows, (c + 1) * tileRows), max: simd.maxs.subarray(c * tileRows, (c + 1) * tileRows) },
                first + c,
              );
          }
          const bandCodes = simd.codes.subarray(0, tiles * plane);
          if (sink) return hand(first, tiles, bandCodes);
          codes.set(bandCodes, at(first));
          return undefined;
        }
        unfilter(filter, data, prev, bpp, sixteen ? 2 : 1);
        for (let c = 0; c < tiles; c++) {
          const out = at(first + c) + inTile * nx;
          const from = c * nx * bpp;
          if (!sixteen) codes.set(data.subarray(from, from + nx), out);
          else for (let x = 0, s = from; x < nx; x++, s += bpp) codes[out + x] = (data[s]! << 8) | data[s + 1]!;
          if (!brickSize) continue;
          rowRanges(codes, out, nx, brickSize, bandRows[c]!, inTile);
          if (whole) fold(bandRows[c]!, first + c);
        }
        return sink && whole ? hand(first, tiles, codes.subarray(0, tiles * plane)) : undefined;
      },
      simd?.rows,
      kernels,
    );
  } finally {
    simd?.release();
  }
  const held = sink ? codes.subarray(0, 0) : codes;
  return {
    firstSlice: page.firstSlice,
    sliceCount: page.sliceCount,
    codes: held,
    ranges,
    decodeMs: performance.now() - started - waitedMs,
    bytes,
  };
}

/** A decoded page's codes written into a volume's codes (x fastest) at their slices. */
export function pageToCodes(
  decoded: Pick<DecodedPage, 'firstSlice' | 'codes'>,
  codes: Uint8Array | Uint16Array,
  sliceVoxels: number,
): void {
  codes.set(decoded.codes, decoded.firstSlice * sliceVoxels);
}
