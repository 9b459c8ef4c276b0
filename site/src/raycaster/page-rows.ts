/**
 * The WebAssembly (SIMD) kernel that takes a 16-bit gray page's rows from inflated to codes and
 * brick ranges (page-rows.wat; page-decode.ts has the figures). Written by hand because what it
 * does is this viewer's own (PNG rows cut into tiles' codes, with the ranges of bricks that
 * straddle them), and the JavaScript it replaces was a third of a page's decode; it is 1.3 KB,
 * so it compiles synchronously even on a main thread (Chromium allows 4 KB there), and the
 * browsers without SIMD decode in JavaScript as before.
 *
 * One kernel a page at a time: a page's decode awaits its inflater between rows, so pages decoded
 * in one thread at once (where no worker can start) must not share a kernel's memory. A page done
 * gives its kernel back for the next (`release`): each holds a band of codes (4 MB for a 16-bit CT
 * page), which would otherwise be garbage a page, collected only at a full collection.
 */
import { PAGE_ROWS_WASM } from './page-rows.wasm';
import { wasmModule } from './wasm-module';

interface Exports {
  memory: WebAssembly.Memory;
  unfilter(filter: number, row: number, prev: number, n: number, bpp: number): number;
  tiles16(from: number, to: number, nx: number, tiles: number, stride: number): void;
  ranges16(codes: number, nx: number, tiles: number, stride: number, size: number, mins: number, maxs: number, outStride: number): void;
}

/**
 * A page's rows, a PNG row at a time, gathered a band (a row of tiles) at a time: a band's tiles
 * are consecutive slices, so its codes go to the volume's in one copy, and its ranges a tile at a time.
 */
export interface RowKernel {
  /** The row being filled and the row before it, stride + 1 bytes each (swap them after each row). */
  rows: [Uint8Array, Uint8Array];
  /** The band's codes (little-endian): tile after tile, ny rows of nx codes each, as the slices are held. */
  codes: Uint16Array;
  /** The band's ranges: per tile, per row, per x brick (ceil(nx / brickSize) a row). */
  mins: Uint16Array;
  maxs: Uint16Array;
  /**
   * Unfilters a row's pixels (`data`, after its filter byte in one of `rows`) in place against the
   * row before (`prev`, the other), and writes its first `tiles` tiles' codes as row `y` of the
   * band's tiles and, with bricks, their ranges. False for a filter type PNG has not.
   */
  row(filter: number, data: Uint8Array, prev: Uint8Array, y: number, tiles: number): boolean;
  /** Gives the kernel back for another page (its views are not to be used after). */
  release(): void;
}

/** Kernels given back, for the next page. */
const spare: Exports[] = [];
const SPARE_KERNELS = 4;

/** The compiled module, or null where this browser has no WebAssembly SIMD (the page decodes in JavaScript). */
const module = wasmModule(PAGE_ROWS_WASM);

const align = (n: number) => Math.ceil(n / 16) * 16;

/**
 * A kernel for rows of `stride` bytes (2 a pixel) holding `columns` tiles of nx × ny voxels, bricks
 * of `brickSize` voxels (0 for none); null where WebAssembly SIMD is not there.
 */
export function rowKernel(stride: number, columns: number, [nx, ny]: [number, number], brickSize: number): RowKernel | null {
  const wasm = module();
  if (!wasm) return null;
  const exports = spare.pop() ?? (new WebAssembly.Instance(wasm).exports as unknown as Exports);
  const cx = brickSize ? Math.ceil(nx / brickSize) : 0;
  const plane = nx * ny;
  const rowBytes = align(stride + 1);
  const rangeBytes = align(2 * columns * ny * cx);
  const at = { row: 0, prev: rowBytes, codes: 2 * rowBytes, mins: 2 * rowBytes + align(2 * columns * plane) };
  const maxs = at.mins + rangeBytes;
  const needed = maxs + rangeBytes;
  const { memory } = exports;
  if (needed > memory.buffer.byteLength) memory.grow(Math.ceil((needed - memory.buffer.byteLength) / 65536));
  const { buffer } = memory;
  return {
    rows: [new Uint8Array(buffer, at.row, stride + 1), new Uint8Array(buffer, at.prev, stride + 1)],
    codes: new Uint16Array(buffer, at.codes, columns * plane),
    mins: new Uint16Array(buffer, at.mins, columns * ny * cx),
    maxs: new Uint16Array(buffer, maxs, columns * ny * cx),
    row(filter, data, prev, y, tiles) {
      if (!exports.unfilter(filter, data.byteOffset, prev.byteOffset, stride, 2)) return false;
      exports.tiles16(data.byteOffset, at.codes + 2 * y * nx, nx, tiles, plane);
      if (brickSize) exports.ranges16(at.codes + 2 * y * nx, nx, tiles, plane, brickSize, at.mins + 2 * y * cx, maxs + 2 * y * cx, ny * cx);
      return true;
    },
    release() {
      if (spare.length < SPARE_KERNELS && !spare.includes(exports)) spare.push(exports);
    },
  };
}
