import { describe, expect, it } from 'vitest';
import { rowRanges, sliceRows } from '../../../site/src/raycaster/occupancy';
import { rowKernel } from '../../../site/src/raycaster/page-rows';

/** Reproducible bytes: noise, with flat runs (air) and steps, so minima and maxima fall anywhere in a brick. */
function bytesOf(n: number, seed: number): Uint8Array {
  const out = new Uint8Array(n);
  for (let i = 0; i < n; i++) {
    seed = (seed * 1103515245 + 12345) & 0x7fffffff;
    out[i] = (i >> 6) % 3 === 0 ? 0 : seed >> 16;
  }
  return out;
}

describe('the 16-bit row kernel (WebAssembly SIMD)', () => {
  it('loads here, as in the browsers the site supports', () => {
    expect(rowKernel(64, 2, 16, 4)).not.toBeNull();
  });

  for (const [nx, size] of [
    [37, 4],
    [37, 8],
    [64, 16],
    [100, 16],
    [512, 16],
    [300, 32],
  ] as const)
    it(`gives a row's codes and each tile's brick ranges as the JavaScript does (${nx} voxels a tile, bricks of ${size})`, () => {
      const tiles = 3;
      const stride = tiles * nx * 2;
      const kernel = rowKernel(stride, tiles, nx, size)!;
      const [row, prev] = kernel.rows;
      const above = bytesOf(stride, nx + size);
      for (let filter = 0; filter < 5; filter++) {
        // The row above, unfiltered, and this row filtered as `filter`: the kernel undoes it.
        prev.set([0, ...above]);
        const want = bytesOf(stride, filter * 7 + nx);
        row.set([filter, ...encode(filter, want, above)]);
        expect(kernel.row(filter, row.subarray(1), prev.subarray(1), tiles, size)).toBe(true);
        const codes = Uint16Array.from({ length: tiles * nx }, (_, i) => (want[2 * i]! << 8) | want[2 * i + 1]!);
        expect(kernel.codes.subarray(0, tiles * nx)).toEqual(codes);
        const cx = Math.ceil(nx / size);
        for (let t = 0; t < tiles; t++) {
          const rows = sliceRows(nx, 1, size);
          rowRanges(codes, t * nx, nx, size, rows, 0);
          expect(kernel.mins.subarray(t * cx, (t + 1) * cx)).toEqual(rows.min);
          expect(kernel.maxs.subarray(t * cx, (t + 1) * cx)).toEqual(rows.max);
        }
      }
      row[0] = 5;
      expect(kernel.row(5, row.subarray(1), prev.subarray(1), tiles, size)).toBe(false);
    });
});

/** PNG's filter `f` of a 16-bit gray row (2 bytes a pixel) against the row above (the encoder's side, written out here). */
function encode(f: number, cur: Uint8Array, prev: Uint8Array): Uint8Array {
  const out = new Uint8Array(cur.length);
  for (let i = 0; i < cur.length; i++) {
    const a = i >= 2 ? cur[i - 2]! : 0;
    const b = prev[i]!;
    const c = i >= 2 ? prev[i - 2]! : 0;
    const p = a + b - c;
    const [pa, pb, pc] = [Math.abs(p - a), Math.abs(p - b), Math.abs(p - c)];
    const paeth = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
    out[i] = cur[i]! - [0, a, b, (a + b) >> 1, paeth][f]!;
  }
  return out;
}
