import { describe, expect, it } from 'vitest';
import {
  checkPages,
  COARSE_VOXELS,
  coarseFactor,
  montageFiles,
  LayoutError,
  locateSlice,
  MAX_PAGE_SIDE,
  PAGE_FILE,
  pageFileName,
  pixelToVoxel,
  planPages,
  tileOrigin,
  type PageInfo,
  type Vec3,
} from '../../../contracts/montage';
import { readManifest } from '../../../contracts/montage-schema';

const asPages = (dims: Vec3, maxSide?: number, maxPixels?: number): PageInfo[] =>
  planPages(dims, maxSide, maxPixels).map((p, i) => ({ ...p, file: `page-${i}.png`, sha256: '', bytes: 0 }));

describe('planPages', () => {
  it('puts a small volume on one near-square page', () => {
    const [page, ...rest] = planPages([256, 256, 108]);
    expect(rest).toHaveLength(0);
    // 10 × 11 tiles: the smallest square-ish page that holds 108 slices (11 × 10 ties; fewer columns wins).
    expect(page).toMatchObject({ firstSlice: 0, sliceCount: 108, columns: 10, rows: 11 });
    expect(page!.width).toBe(10 * 256);
    expect(page!.height).toBe(11 * 256);
  });

  it('splits a volume into several pages when one would pass the limits', () => {
    const pages = planPages([512, 512, 600]);
    for (const page of pages) {
      expect(page.width).toBeLessThanOrEqual(MAX_PAGE_SIDE);
      expect(page.height).toBeLessThanOrEqual(MAX_PAGE_SIDE);
      expect(page.width * page.height).toBeLessThanOrEqual(8192 * 8192);
    }
    expect(pages.reduce((n, p) => n + p.sliceCount, 0)).toBe(600);
    expect(pages.length).toBeGreaterThan(1);
  });

  it('respects a smaller page side', () => {
    const pages = planPages([100, 50, 30], 300);
    for (const page of pages) {
      expect(page.columns * 100).toBeLessThanOrEqual(300);
      expect(page.rows * 50).toBeLessThanOrEqual(300);
    }
    expect(pages.map((p) => p.firstSlice)).toEqual([0, 18]);
  });

  it('refuses a slice wider than a page and non-integer dimensions', () => {
    expect(() => planPages([20000, 10, 10])).toThrow(LayoutError);
    expect(() => planPages([10, 10, 0])).toThrow(/positive integers/);
    expect(() => planPages([10.5, 10, 3])).toThrow(LayoutError);
  });
});

describe('tile arithmetic', () => {
  it('lays tiles out row-major from the top-left', () => {
    expect(tileOrigin({ columns: 4 }, 0, 10, 20)).toEqual({ x: 0, y: 0 });
    expect(tileOrigin({ columns: 4 }, 3, 10, 20)).toEqual({ x: 30, y: 0 });
    expect(tileOrigin({ columns: 4 }, 5, 10, 20)).toEqual({ x: 10, y: 20 });
  });

  it('maps every pixel back to the voxel whose slice origin it came from', () => {
    const dims: Vec3 = [7, 5, 23];
    const pages = asPages(dims, 30);
    const manifest = { dims, pages };
    for (let z = 0; z < 23; z++) {
      const { page, x, y } = locateSlice(manifest, z);
      expect(pixelToVoxel(pages[page]!, x + 6, y + 4, 7, 5)).toEqual([6, 4, z]);
    }
  });

  it('reports padding pixels past the last tile as no voxel', () => {
    const [page] = planPages([4, 4, 3]);
    expect(page).toMatchObject({ columns: 2, rows: 2 });
    expect(pixelToVoxel(page!, 5, 5, 4, 4)).toBeNull();
  });

  it('refuses a slice outside the volume', () => {
    const dims: Vec3 = [4, 4, 3];
    expect(() => locateSlice({ dims, pages: asPages(dims) }, 3)).toThrow(/outside/);
  });
});

describe('checkPages', () => {
  it('accepts what planPages produced', () => {
    const dims: Vec3 = [64, 48, 300];
    expect(() => checkPages({ dims, pages: asPages(dims, 512) })).not.toThrow();
  });

  it('finds gaps, overlaps and wrong sizes', () => {
    const dims: Vec3 = [64, 48, 300];
    const pages = asPages(dims, 512);
    expect(() => checkPages({ dims, pages: pages.slice(1) })).toThrow(/starts at slice/);
    expect(() => checkPages({ dims: [64, 48, 301], pages })).toThrow(/hold 300 slices/);
    expect(() => checkPages({ dims, pages: [{ ...pages[0]!, width: 10 }, ...pages.slice(1)] })).toThrow(/expected/);
  });
});

describe('readManifest', () => {
  const dims: Vec3 = [64, 48, 300];
  const manifest = () => ({
    format: 'tessera-montage',
    version: 1,
    dims,
    spacing: [0.5, 0.5, 1.25],
    orientation: {
      frame: 'RAS',
      axes: [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
      ],
      origin: [-16, -12, -187.5],
    },
    modality: 'CT',
    encoding: { kind: 'gray16', channels: 'rg-high-low' },
    value: { slope: 1, intercept: -1024, unit: 'HU' },
    histogram: { min: -1024, max: 3071, counts: [1, 2, 3] },
    pages: asPages(dims, 512).map((p, i) => ({ ...p, file: pageFileName(i), sha256: 'a'.repeat(64), bytes: 1000 })),
  });

  it('accepts a complete manifest and returns it as the contract types it', () => {
    expect(readManifest(manifest()).dims).toEqual(dims);
  });

  it('reads 16-bit pages of either layout (one 16-bit gray sample as converted now, R and G as before), and no other', () => {
    for (const channels of ['gray-16bit', 'rg-high-low'])
      expect(readManifest({ ...manifest(), encoding: { kind: 'gray16', channels } }).encoding).toEqual({ kind: 'gray16', channels });
    expect(() => readManifest({ ...manifest(), encoding: { kind: 'gray16', channels: 'rgb' } })).toThrow(/encoding\.channels/);
    expect(() => readManifest({ ...manifest(), encoding: { kind: 'gray16' } })).toThrow(/encoding\.channels/);
  });

  it('names the first field that breaks the schema', () => {
    expect(() => readManifest({ ...manifest(), format: 'other' })).toThrow(/format/);
    expect(() => readManifest({ ...manifest(), encoding: { kind: 'gray12' } })).toThrow(/encoding/);
    expect(() => readManifest({ ...manifest(), pages: [{ ...manifest().pages[0]!, file: '../secret.png' }] })).toThrow(/pages\.0\.file/);
    expect(() => readManifest('not an object')).toThrow(LayoutError);
  });

  it('checks the page arithmetic too', () => {
    const m = manifest();
    expect(() => readManifest({ ...m, pages: m.pages.slice(1) })).toThrow(/starts at slice/);
  });

  it('reads a coarse level, and refuses one that is misnamed, larger than the volume or names a page twice', () => {
    const m = manifest();
    const cdims: Vec3 = [32, 24, 150];
    const coarse = {
      dims: cdims,
      pages: asPages(cdims, 512).map((p, i) => ({ ...p, file: pageFileName(i, 'coarse'), sha256: 'b'.repeat(64), bytes: 10 })),
    };
    expect(readManifest({ ...m, coarse }).coarse!.dims).toEqual(cdims);
    expect(montageFiles(readManifest({ ...m, coarse }))).toEqual([
      ...m.pages.map((p) => p.file),
      ...coarse.pages.map((p) => p.file),
      'manifest.json',
    ]);
    expect(() =>
      readManifest({ ...m, coarse: { ...coarse, pages: coarse.pages.map((p, i) => ({ ...p, file: pageFileName(i) })) } }),
    ).toThrow(/coarse-NNN/);
    expect(() =>
      readManifest({
        ...m,
        coarse: {
          dims: [128, 24, 150],
          pages: asPages([128, 24, 150], 2048).map((p, i) => ({
            ...p,
            file: pageFileName(i, 'coarse'),
            sha256: 'b'.repeat(64),
            bytes: 10,
          })),
        },
      }),
    ).toThrow(/larger than the volume/);
    expect(() => readManifest({ ...m, coarse: { ...coarse, pages: [{ ...coarse.pages[0]!, firstSlice: 1 }] } })).toThrow(/starts at slice/);
    expect(m.pages.length).toBeGreaterThan(1);
    expect(() => readManifest({ ...m, pages: m.pages.map((p) => ({ ...p, file: m.pages[0]!.file })) })).toThrow(/names one file twice/);
  });

  it('gives large volumes a coarse level of a few million voxels, and small ones none', () => {
    expect(coarseFactor([256, 256, 256])).toBe(1);
    expect(coarseFactor([512, 512, 1024])).toBe(4);
    expect(coarseFactor([512, 512, 2048])).toBe(6);
    for (const dims of [
      [512, 512, 1024],
      [512, 512, 2048],
      [1024, 1024, 900],
    ] as Vec3[]) {
      const f = coarseFactor(dims);
      expect(dims.reduce((n, d) => n * Math.ceil(d / f), 1)).toBeLessThanOrEqual(COARSE_VOXELS);
      expect(dims.reduce((n, d) => n * Math.ceil(d / (f - 1)), 1)).toBeGreaterThan(COARSE_VOXELS);
    }
  });

  it('names pages as the converter writes and the Worker serves them', () => {
    expect(pageFileName(0)).toBe('page-000.png');
    expect(pageFileName(1234)).toBe('page-1234.png');
    expect(PAGE_FILE.test(pageFileName(1234))).toBe(true);
    expect(PAGE_FILE.test('page-00.png')).toBe(false);
    expect(pageFileName(3, 'coarse')).toBe('coarse-003.png');
    expect(PAGE_FILE.test('coarse-003.png')).toBe(true);
    expect(PAGE_FILE.test('thumb-003.png')).toBe(false);
  });
});
