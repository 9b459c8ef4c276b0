import { deflateSync, inflateSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { planPages, type PageInfo, type Vec3 } from '../../../contracts/montage';
import { pakoSegment } from '../../../converter/png';
import { writePages, type MontageFile } from '../../../converter/pages';
import { brickRanges, brickSize, emptyRanges, foldLayers } from '../../../site/src/raycaster/occupancy';
import {
  decodePage,
  PageIntegrityError,
  pageLayout,
  pageToCodes,
  type DecodedPage,
  type PageLayout,
} from '../../../site/src/raycaster/page-decode';

/** Codes with every row filter's case in them: smooth ramps, noise, flat runs and edges. */
function codes(dims: Vec3, sixteen: boolean): Uint8Array | Uint16Array {
  const [nx, ny, nz] = dims;
  const out = sixteen ? new Uint16Array(nx * ny * nz) : new Uint8Array(nx * ny * nz);
  let seed = 7;
  const noise = () => ((seed = (seed * 1103515245 + 12345) & 0x7fffffff) >> 8) & 0xff;
  for (let z = 0; z < nz; z++)
    for (let y = 0; y < ny; y++)
      for (let x = 0; x < nx; x++) {
        const i = x + nx * (y + ny * z);
        const region = (x >> 3) + (y >> 3) + z;
        const v = region % 3 === 0 ? x * 7 + y * 3 + z : region % 3 === 1 ? noise() * (sixteen ? 257 : 1) : x > nx / 2 ? 40000 : 12;
        out[i] = sixteen ? v & 0xffff : v & 0xff;
      }
  return out;
}

/** The converter's pages for these codes (small pages, so a volume has several and the last is partly padding). */
async function pagesOf(dims: Vec3, layout: PageLayout, values: Uint8Array | Uint16Array) {
  const files: MontageFile[] = [];
  const pages = await writePages(
    { deflate: pakoSegment, write: (f) => void files.push(f) },
    { codes: values, sixteen: layout !== 'gray8', gray16: layout === 'gray16' },
    dims,
    planPages(dims, 1024, 3 * dims[0] * 2 * dims[1]),
    'page',
  );
  return pages.map((page, i) => ({ page, bytes: files[i]!.bytes }));
}

/** How many of a page's rows use each of PNG's five row filters (None, Sub, Up, Avg, Paeth). */
function filtersOf(bytes: Uint8Array, page: PageInfo, pixelBytes: number): number[] {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const data: Uint8Array[] = [];
  for (let at = 8; at < bytes.length; at += 12 + view.getUint32(at))
    if (String.fromCharCode(...bytes.subarray(at + 4, at + 8)) === 'IDAT') data.push(bytes.subarray(at + 8, at + 8 + view.getUint32(at)));
  const rows = inflateSync(Buffer.concat(data));
  const counts = [0, 0, 0, 0, 0];
  for (let y = 0; y < page.height; y++) counts[rows[y * (page.width * pixelBytes + 1)]!]!++;
  return counts;
}

const job = (page: PageInfo, bytes: Uint8Array, dims: Vec3, layout: PageLayout) => ({
  bytes: bytes.slice(),
  page,
  nx: dims[0],
  ny: dims[1],
  nz: dims[2],
  layout,
  brickSize: brickSize(dims),
});

describe('montage pages decoded for the textures', () => {
  it('reads the layout from the encoding: 16-bit gray samples as converted now, R and G as montages and segmentations were', () => {
    expect(pageLayout({ kind: 'gray8' })).toBe('gray8');
    expect(pageLayout({ kind: 'label8' })).toBe('gray8');
    expect(pageLayout({ kind: 'gray16', channels: 'gray-16bit' })).toBe('gray16');
    expect(pageLayout({ kind: 'gray16', channels: 'rg-high-low' })).toBe('rg-high-low');
    expect(pageLayout({ kind: 'label16', channels: 'rg-high-low' })).toBe('rg-high-low');
  });

  // 16-bit gray rows go through the WebAssembly kernel (page-rows.ts), or JavaScript where a browser has no SIMD.
  const ways = [
    ['gray8', true],
    ['gray16', true],
    ['gray16', false],
    ['rg-high-low', true],
  ] as const;
  for (const [layout, kernels] of ways) {
    const sixteen = layout !== 'gray8';
    const how = layout === 'gray16' ? (kernels ? ' in WebAssembly' : ' in JavaScript') : '';
    it(`gives back every stored code of the converter's ${layout} pages${how}, and the brick ranges the whole volume has`, async () => {
      const dims: Vec3 = [37, 21, 11];
      const values = codes(dims, sixteen);
      const pages = await pagesOf(dims, layout, values);
      // The PNG's own header says what it holds: bit depth 8 or 16, colour type 0 (gray) or 2 (RGB).
      expect([pages[0]!.bytes[24], pages[0]!.bytes[25]]).toEqual(layout === 'gray8' ? [8, 0] : layout === 'gray16' ? [16, 0] : [8, 2]);
      // Pages of several rows of tiles, the last with tiles left empty, and (as the converter writes
      // pages now) rows under every filter: a 16-bit gray row is unfiltered into its codes filter by filter.
      expect(pages.length).toBeGreaterThan(1);
      const last = pages.at(-1)!.page;
      expect(last.height).toBeGreaterThan(dims[1]);
      expect(last.sliceCount).toBeLessThan(last.columns * (last.height / dims[1]));
      const filters = pages.map(({ page, bytes }) => filtersOf(bytes, page, { gray8: 1, gray16: 2, 'rg-high-low': 3 }[layout]));
      if (layout !== 'rg-high-low') for (let f = 0; f < 5; f++) expect(filters.reduce((n, counts) => n + counts[f]!, 0)).toBeGreaterThan(0);
      const back = sixteen ? new Uint16Array(values.length) : new Uint8Array(values.length);
      const ranges = emptyRanges(dims);
      // In any order, as the workers finish them.
      for (const { page, bytes } of [...pages].reverse()) {
        const decoded = await decodePage(job(page, bytes, dims, layout), kernels);
        expect(decoded.codes.length).toBe(page.sliceCount * dims[0] * dims[1]);
        expect(decoded.codes instanceof Uint16Array).toBe(sixteen);
        pageToCodes(decoded, back, dims[0] * dims[1]);
        foldLayers(ranges, decoded.ranges);
        // Again into that buffer, scribbled over as a page's is when it comes back for the next:
        // the same codes and ranges, in the same memory.
        const first = { codes: decoded.codes.slice(), min: decoded.ranges.min.slice(), max: decoded.ranges.max.slice() };
        const spare = decoded.codes.buffer as ArrayBuffer;
        new Uint8Array(spare).fill(0x5a);
        const again = await decodePage({ ...job(page, bytes, dims, layout), spare }, kernels);
        expect(again.codes.buffer).toBe(spare);
        expect(again.codes).toEqual(first.codes);
        expect([again.ranges.min, again.ranges.max]).toEqual([first.min, first.max]);
      }
      expect(back).toEqual(values);
      const whole = brickRanges({ dims, codes: values });
      expect(ranges.min).toEqual(whole.min);
      expect(ranges.max).toEqual(whole.max);
    });
  }

  for (const [layout, kernels] of ways) {
    const sixteen = layout !== 'gray8';
    const how = layout === 'gray16' ? (kernels ? ' in WebAssembly' : ' in JavaScript') : '';
    it(`hands a sink each band of ${layout} slices${how} as it is decoded, waiting for it, and holds no page of codes`, async () => {
      const dims: Vec3 = [37, 21, 11];
      const values = codes(dims, sixteen);
      const plane = dims[0] * dims[1];
      const pages = await pagesOf(dims, layout, values);
      const back = sixteen ? new Uint16Array(values.length) : new Uint8Array(values.length);
      const ranges = emptyRanges(dims);
      for (const { page, bytes } of pages) {
        const bands: Array<[number, number]> = [];
        let waiting = false;
        const decoded = await decodePage(job(page, bytes, dims, layout), kernels, async (band) => {
          // The page waits for each band: none comes while the one before is still being taken.
          expect(waiting).toBe(false);
          waiting = true;
          expect(band.codes.length).toBe(band.sliceCount * plane);
          expect(band.codes instanceof Uint16Array).toBe(sixteen);
          const copy = band.codes.slice();
          await new Promise((go) => setTimeout(go, 1));
          // Still the band's codes after the wait: the view stays valid until the sink is done.
          expect(band.codes).toEqual(copy);
          back.set(band.codes, band.firstSlice * plane);
          bands.push([band.firstSlice, band.sliceCount]);
          waiting = false;
        });
        expect(decoded.codes.length).toBe(0);
        // A band a row of tiles, in order, covering the page's slices.
        const expected: Array<[number, number]> = [];
        for (let k = 0; k < page.sliceCount; k += page.columns)
          expected.push([page.firstSlice + k, Math.min(page.columns, page.sliceCount - k)]);
        expect(bands).toEqual(expected);
        foldLayers(ranges, decoded.ranges);
      }
      expect(back).toEqual(values);
      const whole = brickRanges({ dims, codes: values });
      expect(ranges.min).toEqual(whole.min);
      expect(ranges.max).toEqual(whole.max);
    });
  }

  it('passes a sink’s failure on as it is, not as a damaged page', async () => {
    const dims: Vec3 = [37, 21, 11];
    for (const kernels of [true, false]) {
      const { page, bytes } = (await pagesOf(dims, 'gray16', codes(dims, true)))[0]!;
      const refused = decodePage(job(page, bytes, dims, 'gray16'), kernels, () => Promise.reject(new RangeError('the upload is over')));
      await expect(refused).rejects.toThrow(RangeError);
    }
  });

  for (const layout of ['gray16', 'rg-high-low'] as const)
    it(`gives 16-bit codes from ${layout} pages whose bytes are low then high, as the RG8 texture takes them (volume.glsl CODE_OF_BYTES)`, async () => {
      const dims: Vec3 = [3, 2, 1];
      const values = Uint16Array.from([0x1234, 0xff00, 0x00ff, 1, 65535, 40000]);
      const { page, bytes } = (await pagesOf(dims, layout, values))[0]!;
      const decoded: DecodedPage = await decodePage(job(page, bytes, dims, layout));
      const texels = new Uint8Array(decoded.codes.buffer, decoded.codes.byteOffset, 4);
      expect([...texels]).toEqual([0x34, 0x12, 0x00, 0xff]);
    });

  it('writes 16-bit gray pages smaller than the same codes over R and G', async () => {
    const dims: Vec3 = [64, 64, 16];
    const values = codes(dims, true);
    const size = async (layout: PageLayout) => (await pagesOf(dims, layout, values)).reduce((n, p) => n + p.bytes.length, 0);
    expect(await size('gray16')).toBeLessThan(await size('rg-high-low'));
  });

  it('refuses a page whose bytes differ from the manifest’s checksum, or that is not the page described', async () => {
    const dims: Vec3 = [16, 8, 4];
    const { page, bytes } = (await pagesOf(dims, 'gray8', codes(dims, false)))[0]!;
    const damaged = bytes.slice();
    damaged[damaged.length - 20]! ^= 0xff;
    await expect(decodePage(job(page, damaged, dims, 'gray8'))).rejects.toThrow(PageIntegrityError);
    await expect(decodePage(job(page, damaged, dims, 'gray8'))).rejects.toThrow(/checksum does not match/);
    await expect(decodePage(job(page, bytes, dims, 'gray16'))).rejects.toThrow(/not the page its manifest describes/);
    await expect(decodePage(job(page, bytes, dims, 'rg-high-low'))).rejects.toThrow(/not the page its manifest describes/);
    await expect(decodePage(job({ ...page, width: page.width + 1 }, bytes, dims, 'gray8'))).rejects.toThrow(PageIntegrityError);
    // A 16-bit gray page is not taken for one split over R and G.
    const wide = (await pagesOf(dims, 'gray16', codes(dims, true)))[0]!;
    await expect(decodePage(job(wide.page, wide.bytes, dims, 'rg-high-low'))).rejects.toThrow(/not the page its manifest describes/);
  });

  it('refuses a page that matches its checksum but has a row filter PNG has not, in WebAssembly and in JavaScript', async () => {
    const dims: Vec3 = [16, 8, 4];
    const { page, bytes } = (await pagesOf(dims, 'gray16', codes(dims, true)))[0]!;
    // The same page with its third row's filter byte set to `filter`, re-deflated into one IDAT.
    const view = new DataView(bytes.buffer, bytes.byteOffset);
    const idat = 33 + 8;
    const rows = inflateSync(bytes.subarray(idat, idat + view.getUint32(33)));
    const third = 2 * (page.width * 2 + 1);
    const forge = async (filter: number) => {
      rows[third] = filter;
      const data = deflateSync(rows);
      const forged = new Uint8Array(33 + 12 + data.length + 12);
      forged.set(bytes.subarray(0, 33));
      new DataView(forged.buffer).setUint32(33, data.length);
      forged.set([0x49, 0x44, 0x41, 0x54], 37);
      forged.set(data, idat);
      forged.set([0, 0, 0, 0, 0x49, 0x45, 0x4e, 0x44], idat + data.length + 4);
      const { sha256Hex } = await import('../../../contracts/digest');
      return { page: { ...page, sha256: await sha256Hex(forged) }, bytes: forged };
    };
    // Forged with its own filter byte, the page decodes as the converter's does.
    const same = await forge(rows[third]!);
    const decoded = await decodePage(job(page, bytes, dims, 'gray16'));
    const bad = await forge(5);
    for (const kernels of [true, false]) {
      expect((await decodePage(job(same.page, same.bytes, dims, 'gray16'), kernels)).codes).toEqual(decoded.codes);
      await expect(decodePage(job(bad.page, bad.bytes, dims, 'gray16'), kernels)).rejects.toThrow(/damaged \(its image data/);
    }
  });

  it('refuses a page that matches its checksum but whose image data is cut short, without throwing anything else', async () => {
    const dims: Vec3 = [16, 8, 4];
    const { page, bytes } = (await pagesOf(dims, 'gray8', codes(dims, false)))[0]!;
    // Keep the signature and IHDR, cut the IDAT's data short and fix its length: a page no converter wrote.
    const view = new DataView(bytes.buffer, bytes.byteOffset);
    const idatLength = view.getUint32(33);
    const cut = bytes.slice(0, 33 + 8 + Math.floor(idatLength / 2));
    new DataView(cut.buffer).setUint32(33, Math.floor(idatLength / 2));
    const { sha256Hex } = await import('../../../contracts/digest');
    const forged = { ...page, sha256: await sha256Hex(cut) };
    await expect(decodePage(job(forged, cut, dims, 'gray8'))).rejects.toThrow(/damaged/);
  });
});
