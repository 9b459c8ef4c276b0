/**
 * The WebAssembly (SIMD) kernel that takes a 16-bit gray page's rows from inflated to codes and
 * brick ranges (page-rows.wat; page-decode.ts has the figures). Written by hand because what it
 * does is this viewer's own (PNG rows cut into tiles' codes, with the ranges of bricks that
 * straddle them), and the JavaScript it replaces was a third of a page's decode; it is 1.2 KB,
 * so it compiles synchronously even on a main thread (Chromium allows 4 KB there), and the
 * browsers without SIMD decode in JavaScript as before.
 *
 * One kernel a page: a page's decode awaits its inflater between rows, so pages decoded in one
 * thread at once (where no worker can start) must not share the kernel's memory.
 */
import { PAGE_ROWS_WASM } from './page-rows.wasm';

interface Exports {
  memory: WebAssembly.Memory;
  unfilter(filter: number, row: number, prev: number, n: number, bpp: number): number;
  swap16(from: number, to: number, count: number): void;
  ranges16(codes: number, nx: number, tiles: number, size: number, mins: number, maxs: number): void;
}

/** A page's rows, a PNG row at a time: its two row buffers (filter byte first), and what one row gives. */
export interface RowKernel {
  /** The row being filled and the row before it, stride + 1 bytes each (swap them after each row). */
  rows: [Uint8Array, Uint8Array];
  /** The row's codes (little-endian, tiles × nx) once `row` has run, and the row's ranges per tile and x brick. */
  codes: Uint16Array;
  mins: Uint16Array;
  maxs: Uint16Array;
  /**
   * Unfilters a row's pixels (`data`, after its filter byte in one of `rows`) in place against the
   * row before (`prev`, the other), writes its first `tiles` tiles' codes to `codes` and, with
   * `brickSize`, their ranges to `mins` and `maxs`. False for a filter type PNG has not.
   */
  row(filter: number, data: Uint8Array, prev: Uint8Array, tiles: number, brickSize: number): boolean;
}

let compiled: WebAssembly.Module | null | undefined;

/** The compiled module, or null where this browser has no WebAssembly SIMD (the page decodes in JavaScript). */
function module(): WebAssembly.Module | null {
  if (compiled !== undefined) return compiled;
  try {
    const bytes = Uint8Array.from(atob(PAGE_ROWS_WASM), (c) => c.charCodeAt(0));
    compiled = typeof WebAssembly === 'object' && WebAssembly.validate(bytes) ? new WebAssembly.Module(bytes) : null;
  } catch {
    compiled = null;
  }
  return compiled;
}

const align = (n: number) => Math.ceil(n / 16) * 16;

/**
 * A kernel for rows of `stride` bytes (2 a pixel) holding `columns` tiles of `nx` voxels, bricks of
 * `brickSize` voxels (0 for none); null where WebAssembly SIMD is not there.
 */
export function rowKernel(stride: number, columns: number, nx: number, brickSize: number): RowKernel | null {
  const wasm = module();
  if (!wasm) return null;
  const exports = new WebAssembly.Instance(wasm).exports as unknown as Exports;
  const cx = brickSize ? Math.ceil(nx / brickSize) : 0;
  const rowBytes = align(stride + 1);
  const at = { row: 0, prev: rowBytes, codes: 2 * rowBytes, mins: 2 * rowBytes + align(stride) };
  const maxs = at.mins + align(2 * columns * cx);
  const needed = maxs + align(2 * columns * cx);
  const { memory } = exports;
  if (needed > memory.buffer.byteLength) memory.grow(Math.ceil((needed - memory.buffer.byteLength) / 65536));
  const { buffer } = memory;
  return {
    rows: [new Uint8Array(buffer, at.row, stride + 1), new Uint8Array(buffer, at.prev, stride + 1)],
    codes: new Uint16Array(buffer, at.codes, stride / 2),
    mins: new Uint16Array(buffer, at.mins, columns * cx),
    maxs: new Uint16Array(buffer, maxs, columns * cx),
    row(filter, data, prev, tiles, size) {
      if (!exports.unfilter(filter, data.byteOffset, prev.byteOffset, stride, 2)) return false;
      exports.swap16(data.byteOffset, at.codes, tiles * nx);
      if (size) exports.ranges16(at.codes, nx, tiles, size, at.mins, maxs);
      return true;
    },
  };
}
