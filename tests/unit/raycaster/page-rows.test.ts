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
    expect(rowKernel(64, 2, [16, 4], 4)).not.toBeNull();
  });

  it('gives pages decoded at once kernels of their own, and a page done its kernel to the next', () => {
    const first = rowKernel(64, 2, [16, 4], 4)!;
    const second = rowKernel(64, 2, [16, 4], 4)!;
    expect(second.codes.buffer).not.toBe(first.codes.buffer);
    first.release();
    const third = rowKernel(64, 2, [16, 4], 4)!;
    expect(third.codes.buffer).toBe(first.codes.buffer);
    // A larger page grows the memory it is given back.
    third.release();
    const large = rowKernel(8192, 8, [512, 512], 16)!;
    expect(large.codes.length).toBe(8 * 512 * 512);
    second.release();
    large.release();
  });

  for (const [nx, size] of [
    [37, 4],
    [37, 8],
    [64, 16],
    [100, 16],
    [512, 16],
    [300, 32],
  ] as const)
    it(`gives a band's codes and each tile's brick ranges as the JavaScript does (${nx} voxels a tile row, bricks of ${size})`, () => {
      // A band of 3 tiles, 5 rows deep: row y is filtered with filter y, so every filter is undone.
      const [tiles, ny] = [3, 5];
      const stride = tiles * nx * 2;
      const kernel = rowKernel(stride, tiles, [nx, ny], size)!;
      const [row, prev] = kernel.rows;
      const plane = nx * ny;
      const codes = new Uint16Array(tiles * plane);
      for (let y = 0; y < ny; y++) {
        // The row above, unfiltered, and this row filtered as `filter`: the kernel undoes it.
        const above = bytesOf(stride, nx + size + y);
        const want = bytesOf(stride, y * 7 + nx);
        prev.set([0, ...above]);
        row.set([y, ...encode(y, want, above)]);
        expect(kernel.row(y, row.subarray(1), prev.subarray(1), y, tiles)).toBe(true);
        for (let t = 0; t < tiles; t++)
          for (let x = 0; x < nx; x++) codes[t * plane + y * nx + x] = (want[2 * (t * nx + x)]! << 8) | want[2 * (t * nx + x) + 1]!;
      }
      expect(kernel.codes).toEqual(codes);
      const cx = Math.ceil(nx / size);
      for (let t = 0; t < tiles; t++) {
        const rows = sliceRows(nx, ny, size);
        for (let y = 0; y < ny; y++) rowRanges(codes, t * plane + y * nx, nx, size, rows, y);
        expect(kernel.mins.subarray(t * ny * cx, (t + 1) * ny * cx)).toEqual(rows.min);
        expect(kernel.maxs.subarray(t * ny * cx, (t + 1) * ny * cx)).toEqual(rows.max);
      }
      row[0] = 5;
      expect(kernel.row(5, row.subarray(1), prev.subarray(1), 0, tiles)).toBe(false);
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
