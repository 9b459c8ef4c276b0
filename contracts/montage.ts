/**
 * The montage contract, shared by the converter (converter/) and the renderer.
 *
 * A volume of nx × ny × nz voxels (closest-canonical RAS+: x toward the patient's right, y anterior,
 * z superior) is stored as one or more PNG pages. On a page, slice `firstSlice + k` sits at tile row
 * floor(k / columns), column k mod columns; inside a tile, pixel (column i, row j) counted from the
 * top-left holds voxel (x = i, y = j). No flips, so a tile uploads straight into a 3D texture.
 */
import type { z } from 'zod';
import type {
  EncodingSchema,
  HistogramSchema,
  MontageManifestSchema,
  OrientationSchema,
  PageInfoSchema,
  ValueMappingSchema,
} from './montage-schema';

/** The largest side a page may have: within every current browser's image and canvas limits. */
export const MAX_PAGE_SIDE = 16384;
/**
 * Default cap on pixels per page (4096², 64 MiB decoded): small enough that a page decodes in a
 * fraction of a second and several decode at once within a phone's memory, large enough that a
 * thin-slice CT is a few dozen requests. (Manifests with larger pages, up to MAX_PAGE_SIDE, stay readable.)
 */
export const DEFAULT_MAX_PAGE_PIXELS = 4096 * 4096;
/**
 * Volumes of more voxels than this get a coarse level (`coarse` in the manifest): box-filtered by
 * the smallest factor that brings it within COARSE_VOXELS, loaded and shown first.
 */
export const COARSE_ABOVE_VOXELS = 32 * 1024 * 1024;
export const COARSE_VOXELS = 4 * 1024 * 1024;

export const MANIFEST_FORMAT = 'tessera-montage';
export const MANIFEST_VERSION = 1;

export type Vec3 = [number, number, number];

/** A page's file name: what the converter writes and the Worker serves (no path, no odd characters). */
export const PAGE_FILE = /^(page|coarse)-[0-9]{3,5}\.png$/;

// The manifest's types come from its schema (montage-schema.ts) as types only, so that pages that
// only read manifests do not carry the schema library.
export type Encoding = z.infer<typeof EncodingSchema>;
export type ValueMapping = z.infer<typeof ValueMappingSchema>;
export type Histogram = z.infer<typeof HistogramSchema>;
export type Orientation = z.infer<typeof OrientationSchema>;
export type PageInfo = z.infer<typeof PageInfoSchema>;
export type MontageManifest = z.infer<typeof MontageManifestSchema>;

/** The geometry of one page before its bytes exist. */
export type PagePlan = Pick<PageInfo, 'firstSlice' | 'sliceCount' | 'columns' | 'rows' | 'width' | 'height'>;

/** Thrown when a volume cannot be laid out within the limits. */
export class LayoutError extends Error {
  override name = 'LayoutError';
}

function assertDims(dims: Vec3): void {
  for (const n of dims) {
    if (!Number.isInteger(n) || n < 1) throw new LayoutError(`dimensions must be positive integers, got ${dims.join('×')}`);
  }
}

/**
 * Splits nz slices of nx × ny into pages no wider or taller than maxSide and no larger than
 * maxPixels, each as close to square as the tiles allow (fewest pages, then least wasted area).
 */
export function planPages(dims: Vec3, maxSide = MAX_PAGE_SIDE, maxPixels = DEFAULT_MAX_PAGE_PIXELS): PagePlan[] {
  assertDims(dims);
  const [nx, ny, nz] = dims;
  if (nx > maxSide || ny > maxSide) {
    throw new LayoutError(`a ${nx}×${ny} slice does not fit a page side of ${maxSide} px; downsample it first (--max-dim)`);
  }
  const maxColumns = Math.floor(maxSide / nx);
  const maxRows = Math.floor(maxSide / ny);
  const perPage = Math.min(maxColumns * maxRows, Math.max(1, Math.floor(maxPixels / (nx * ny))));
  const plans: PagePlan[] = [];
  for (let first = 0; first < nz; first += perPage) {
    const count = Math.min(perPage, nz - first);
    const { columns, rows } = gridFor(count, nx, ny, maxColumns, maxRows);
    plans.push({ firstSlice: first, sliceCount: count, columns, rows, width: columns * nx, height: rows * ny });
  }
  return plans;
}

/** The columns × rows grid for `count` tiles that keeps the page nearest to square. */
function gridFor(count: number, nx: number, ny: number, maxColumns: number, maxRows: number): { columns: number; rows: number } {
  let best = { columns: Math.min(count, maxColumns), rows: Math.ceil(count / Math.min(count, maxColumns)) };
  let bestScore = Infinity;
  for (let columns = 1; columns <= Math.min(count, maxColumns); columns++) {
    const rows = Math.ceil(count / columns);
    if (rows > maxRows) continue;
    const width = columns * nx;
    const height = rows * ny;
    const score = Math.max(width, height) * 1e6 + (width * height - count * nx * ny);
    if (score < bestScore) {
      bestScore = score;
      best = { columns, rows };
    }
  }
  return best;
}

/** Top-left pixel of slice `firstSlice + k` on its page. */
export function tileOrigin(page: Pick<PageInfo, 'columns'>, k: number, nx: number, ny: number): { x: number; y: number } {
  return { x: (k % page.columns) * nx, y: Math.floor(k / page.columns) * ny };
}

/** Where slice z of the volume lives: which page, and the tile's top-left pixel there. */
export function locateSlice(manifest: Pick<MontageManifest, 'dims' | 'pages'>, z: number): { page: number; x: number; y: number } {
  const [nx, ny, nz] = manifest.dims;
  if (!Number.isInteger(z) || z < 0 || z >= nz) throw new LayoutError(`slice ${z} is outside 0..${nz - 1}`);
  const page = manifest.pages.findIndex((p) => z >= p.firstSlice && z < p.firstSlice + p.sliceCount);
  const info = manifest.pages[page];
  if (!info) throw new LayoutError(`no page holds slice ${z}`);
  return { page, ...tileOrigin(info, z - info.firstSlice, nx, ny) };
}

/** Page pixel (px, py) → voxel (x, y, z), or null for padding past the last tile. */
export function pixelToVoxel(page: PagePlan, px: number, py: number, nx: number, ny: number): Vec3 | null {
  const k = Math.floor(py / ny) * page.columns + Math.floor(px / nx);
  if (k >= page.sliceCount || px >= page.width || py >= page.height) return null;
  return [px % nx, py % ny, page.firstSlice + k];
}

/** Checks that a manifest's pages cover slices 0..nz-1 exactly once and fit their declared size. */
export function checkPages(manifest: Pick<MontageManifest, 'dims' | 'pages'>, maxSide = MAX_PAGE_SIDE): void {
  const [nx, ny, nz] = manifest.dims;
  assertDims(manifest.dims);
  let next = 0;
  for (const page of manifest.pages) {
    if (page.firstSlice !== next) throw new LayoutError(`page ${page.file} starts at slice ${page.firstSlice}, expected ${next}`);
    if (page.sliceCount < 1 || page.sliceCount > page.columns * page.rows) {
      throw new LayoutError(`page ${page.file} holds ${page.sliceCount} slices in a ${page.columns}×${page.rows} grid`);
    }
    if (page.width !== page.columns * nx || page.height !== page.rows * ny) {
      throw new LayoutError(`page ${page.file} is ${page.width}×${page.height}, expected ${page.columns * nx}×${page.rows * ny}`);
    }
    if (page.width > maxSide || page.height > maxSide) throw new LayoutError(`page ${page.file} exceeds ${maxSide} px`);
    next += page.sliceCount;
  }
  if (next !== nz) throw new LayoutError(`pages hold ${next} slices, the volume has ${nz}`);
}

/** The file name of page `index` (0-based), as the converter writes it (`coarse-…` for the coarse level). */
export function pageFileName(index: number, level: 'page' | 'coarse' = 'page'): string {
  return `${level}-${String(index).padStart(3, '0')}.png`;
}

/** Every object of a montage: pages, coarse pages, thumbnail and the manifest itself. */
export function montageFiles(m: Pick<MontageManifest, 'pages' | 'coarse' | 'thumbnail'>): string[] {
  return [
    ...m.pages.map((p) => p.file),
    ...(m.coarse?.pages.map((p) => p.file) ?? []),
    ...(m.thumbnail ? [m.thumbnail.file] : []),
    'manifest.json',
  ];
}

/** The bytes of every page, coarse page and thumbnail. */
export function montageBytes(m: Pick<MontageManifest, 'pages' | 'coarse' | 'thumbnail'>): number {
  const sum = (pages: PageInfo[]) => pages.reduce((n, p) => n + p.bytes, 0);
  return sum(m.pages) + sum(m.coarse?.pages ?? []) + (m.thumbnail?.bytes ?? 0);
}

/**
 * The integer factor a coarse level shrinks each side by: the smallest (at least 2) within
 * `target` voxels, for volumes of more than `above` voxels; 1 (no coarse level) for the others.
 */
export function coarseFactor(dims: Vec3, above = COARSE_ABOVE_VOXELS, target = COARSE_VOXELS): number {
  if (dims[0] * dims[1] * dims[2] <= above) return 1;
  for (let f = 2; ; f++) if (Math.ceil(dims[0] / f) * Math.ceil(dims[1] / f) * Math.ceil(dims[2] / f) <= target) return f;
}

/**
 * The geometry of a volume box-filtered from `dims` to `coarse` voxels over the same box: the outer
 * faces stay where they were, so a coarse copy frames exactly as the full one.
 */
export function coarseGeometry(
  dims: Vec3,
  spacing: Vec3,
  origin: Vec3,
  axes: [Vec3, Vec3, Vec3],
  coarse: Vec3,
): { spacing: Vec3; origin: Vec3 } {
  const s = [0, 1, 2].map((a) => (spacing[a]! * dims[a]!) / coarse[a]!) as Vec3;
  // Voxel 0's centre moves from half a fine voxel to half a coarse one inside the first face.
  const o = [0, 1, 2].map((k) => origin[k]! + [0, 1, 2].reduce((sum, a) => sum + (axes[a]![k]! * (s[a]! - spacing[a]!)) / 2, 0)) as Vec3;
  return { spacing: s, origin: o };
}

/**
 * The coarse level as a manifest of its own (same encoding, value mapping and box; its dims,
 * spacing and pages), or null when the manifest has none: what a loader shows first.
 */
export function coarseManifest(m: MontageManifest): MontageManifest | null {
  if (!m.coarse) return null;
  const { coarse, ...rest } = m;
  const geometry = coarseGeometry(m.dims, m.spacing, m.orientation.origin, m.orientation.axes, coarse.dims);
  return {
    ...rest,
    dims: coarse.dims,
    spacing: geometry.spacing,
    orientation: { ...m.orientation, origin: geometry.origin },
    pages: coarse.pages,
  };
}

/**
 * The box in patient space (RAS mm) that a volume's voxels fill: the voxel grid's outer corners
 * (half a voxel beyond the first and last centres) through the manifest's orientation.
 */
export function patientBounds(m: Pick<MontageManifest, 'dims' | 'spacing' | 'orientation'>): { min: Vec3; max: Vec3 } {
  const min: Vec3 = [Infinity, Infinity, Infinity];
  const max: Vec3 = [-Infinity, -Infinity, -Infinity];
  for (let corner = 0; corner < 8; corner++) {
    const index = [0, 1, 2].map((a) => ((corner >> a) & 1 ? m.dims[a]! - 0.5 : -0.5));
    for (let k = 0; k < 3; k++) {
      let p = m.orientation.origin[k]!;
      for (let a = 0; a < 3; a++) p += m.orientation.axes[a]![k]! * index[a]! * m.spacing[a]!;
      min[k] = Math.min(min[k]!, p);
      max[k] = Math.max(max[k]!, p);
    }
  }
  return { min, max };
}
