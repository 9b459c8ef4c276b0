/**
 * The converter's core: an input (source.ts) to a montage (pages, coarse pages, thumbnail,
 * manifest), with no file system and no node: module, so the same code runs in the CLI
 * (convert.ts writes what it makes into a folder) and in the browser's converter worker (which
 * keeps it in memory). What differs between the two is handed in as a Platform.
 */
import { boxFilter } from '../contracts/box-filter';
import { sha256Hex } from '../contracts/digest';
import {
  coarseFactor,
  DEFAULT_MAX_PAGE_PIXELS,
  MANIFEST_FORMAT,
  MANIFEST_VERSION,
  MAX_PAGE_SIDE,
  pageFileName,
  planPages,
  type MontageManifest,
  type PageInfo,
  type PagePlan,
  type Vec3,
} from '../contracts/montage';
import type { CodecModules } from './codecs/decode';
import { InputError } from './errors';
import { JS_INFLATERS, type Inflaters } from './inflate';
import { encodePng, pakoSegment, type DeflateSegment } from './png';
import { encodeValues, type Encoded } from './quantize';
import { needsWasmCodecs, readInput } from './read-input';
import { describeGeometry, toClosestCanonical } from './reorient';
import { downsample } from './resample';
import type { InputSource } from './source';
import { anteriorMip, codeAt } from './thumbnail';
import { DEFAULT_LIMITS, type Limits, type Volume } from './volume';

export interface ConvertOptions {
  bits?: 8 | 16;
  window?: [number, number];
  maxDim?: number;
  frame?: number;
  /** Overrides the modality the input states (NIfTI states none). */
  modality?: string;
  limits?: Partial<Limits>;
  maxPageSide?: number;
  maxPagePixels?: number;
  /** The series of a folder holding several (its number in --list-series, or its UID). */
  series?: string;
  /** Volumes of more voxels than this get a coarse level (default COARSE_ABOVE_VOXELS; tests lower it). */
  coarseAbove?: number;
}

/** What the CLI and the browser do differently. */
export interface Platform {
  deflate: DeflateSegment;
  inflaters: Inflaters;
  /** The WebAssembly codecs, loaded only for inputs whose transfer syntax needs them. */
  loadCodecs(): Promise<CodecModules>;
}

/** The browser's platform: the core's own inflaters, pako (in this thread unless a pool is given); the codecs as the caller loads them. */
export function jsPlatform(loadCodecs: () => Promise<CodecModules>, deflate: DeflateSegment = pakoSegment): Platform {
  return { deflate, inflaters: JS_INFLATERS, loadCodecs };
}

/** A montage file as it is made: pages first, then the thumbnail, the manifest last. */
export interface MontageFile {
  name: string;
  bytes: Uint8Array;
}

export interface CoreHooks {
  /** Each file once made (the CLI writes it at once, so memory holds one page at a time). */
  write(file: MontageFile): void | Promise<void>;
  /** Slices written to pages so far, of the volume's. */
  onSlices?(done: number, total: number): void;
  /** The volume has been read (its dimensions), before the pages are made. */
  onRead?(dims: Vec3): void;
}

export interface CoreResult {
  manifest: MontageManifest;
  notes: string[];
}

/** Fills row y of a page with the codes of its tiles; padding past the last tile stays zero. */
function pageRows(encoded: Encoded, plan: PagePlan, nx: number, ny: number) {
  const { codes } = encoded;
  const sixteen = encoded.encoding.kind === 'gray16';
  const values = 'offset' in codes ? codes.data : codes;
  const offset = 'offset' in codes ? codes.offset : 0;
  return (y: number, out: Uint8Array) => {
    out.fill(0);
    const tileRow = Math.floor(y / ny);
    const j = y % ny;
    for (let column = 0; column < plan.columns; column++) {
      const k = tileRow * plan.columns + column;
      if (k >= plan.sliceCount) break;
      const src = (plan.firstSlice + k) * nx * ny + j * nx;
      if (sixteen) {
        let o = column * nx * 3;
        for (let i = 0; i < nx; i++, o += 3) {
          const v = values[src + i]! - offset;
          out[o] = v >> 8;
          out[o + 1] = v & 0xff;
        }
      } else {
        out.set((values as Uint8Array).subarray(src, src + nx), column * nx);
      }
    }
  };
}

interface PageWriter {
  deflate: DeflateSegment;
  write: CoreHooks['write'];
  /** Called with the slices finished as each row of tiles completes. */
  onSlices?: (n: number) => void;
}

/** Makes the pages of `encoded` (plans from planPages), named for their level. */
async function writePages(
  writer: PageWriter,
  encoded: Encoded,
  dims: Vec3,
  plans: PagePlan[],
  level: 'page' | 'coarse',
): Promise<PageInfo[]> {
  const pages: PageInfo[] = [];
  for (const [index, plan] of plans.entries()) {
    const rows = pageRows(encoded, plan, dims[0], dims[1]);
    const ny = dims[1];
    const row = (y: number, out: Uint8Array) => {
      rows(y, out);
      if (writer.onSlices && y % ny === ny - 1) {
        const tileRow = Math.floor(y / ny);
        writer.onSlices(Math.max(0, Math.min(plan.columns, plan.sliceCount - tileRow * plan.columns)));
      }
    };
    const png = await encodePng(
      { width: plan.width, height: plan.height, channels: encoded.encoding.kind === 'gray16' ? 3 : 1, row },
      writer.deflate,
    );
    const file = pageFileName(index, level);
    await writer.write({ name: file, bytes: png });
    pages.push({ file, sha256: await sha256Hex(png), bytes: png.byteLength, ...plan });
  }
  return pages;
}

/** The volume a reader produced, made ready for pages: RAS+ order, downsampled if asked. */
export function prepareVolume(
  source: InputSource,
  options: ConvertOptions,
  limits: Limits,
  codecs: CodecModules | null = null,
  inflaters: Inflaters = JS_INFLATERS,
): Volume {
  let volume = readInput(source, {
    limits,
    codecs,
    inflaters,
    ...(options.frame !== undefined ? { frame: options.frame } : {}),
    ...(options.series !== undefined ? { series: options.series } : {}),
  });
  volume = toClosestCanonical(volume);
  if (options.maxDim !== undefined) volume = downsample(volume, options.maxDim);
  if (options.modality) {
    volume = { ...volume, modality: options.modality, unit: volume.unit || (options.modality === 'CT' ? 'HU' : '') };
  }
  return volume;
}

/**
 * Converts an input into a montage, handing each file to `hooks.write` as it is made (the pages,
 * the coarse pages, the thumbnail, then manifest.json). The manifest is not checked against its
 * schema here (that library stays out of the browser): the CLI checks what it writes, the Worker
 * what it is sent.
 */
export async function convertSource(
  source: InputSource,
  options: ConvertOptions,
  platform: Platform,
  hooks: CoreHooks,
): Promise<CoreResult> {
  const limits = { ...DEFAULT_LIMITS, ...options.limits };
  if (options.maxDim !== undefined && !(Number.isInteger(options.maxDim) && options.maxDim >= 1))
    throw new InputError('--max-dim must be a positive integer');
  const codecs = needsWasmCodecs(source) ? await platform.loadCodecs() : null;
  const volume = prepareVolume(source, options, limits, codecs, platform.inflaters);
  hooks.onRead?.(volume.dims);
  const encoded = encodeValues(volume, {
    ...(options.bits ? { bits: options.bits } : {}),
    ...(options.window ? { window: options.window } : {}),
  });
  const maxSide = options.maxPageSide ?? MAX_PAGE_SIDE;
  const maxPixels = options.maxPagePixels ?? DEFAULT_MAX_PAGE_PIXELS;
  const { spacing, orientation } = describeGeometry(volume.affine);
  let slicesDone = 0;
  const total = volume.dims[2];
  const writer: PageWriter = {
    deflate: platform.deflate,
    write: hooks.write,
    onSlices: (n) => {
      slicesDone += n;
      hooks.onSlices?.(slicesDone, total);
    },
  };
  const pages = await writePages(writer, encoded, volume.dims, planPages(volume.dims, maxSide, maxPixels), 'page');
  // The coarse level of a large volume (contracts: coarseFactor, boxFilter): the same codes
  // box-filtered, on pages of their own, for a first picture while the full pages load.
  let coarse: MontageManifest['coarse'];
  const factor = coarseFactor(volume.dims, options.coarseAbove);
  if (factor > 1) {
    const small = boxFilter(codeAt(encoded.codes), volume.dims, factor, encoded.encoding.kind === 'gray16');
    const coarsePages = await writePages(
      { deflate: platform.deflate, write: hooks.write },
      { ...encoded, codes: small.codes },
      small.dims,
      planPages(small.dims, maxSide, maxPixels),
      'coarse',
    );
    coarse = { dims: small.dims, pages: coarsePages };
  }
  const thumb = anteriorMip(encoded.codes, volume.dims, spacing);
  const thumbPng = await encodePng(
    {
      width: thumb.width,
      height: thumb.height,
      channels: 1,
      row: (y, out) => out.set(thumb.pixels.subarray(y * thumb.width, (y + 1) * thumb.width)),
    },
    platform.deflate,
  );
  await hooks.write({ name: 'thumbnail.png', bytes: thumbPng });
  const manifest: MontageManifest = {
    format: MANIFEST_FORMAT,
    version: MANIFEST_VERSION,
    dims: volume.dims,
    spacing,
    orientation,
    modality: volume.modality,
    encoding: encoded.encoding,
    value: encoded.value,
    histogram: encoded.histogram,
    ...(volume.lossy ? { lossyCompression: volume.lossy } : {}),
    pages,
    ...(coarse ? { coarse } : {}),
    thumbnail: {
      file: 'thumbnail.png',
      width: thumb.width,
      height: thumb.height,
      bytes: thumbPng.byteLength,
      sha256: await sha256Hex(thumbPng),
    },
  };
  await hooks.write({ name: 'manifest.json', bytes: manifestBytes(manifest) });
  return { manifest, notes: [...volume.notes, ...encoded.notes] };
}

/** manifest.json as the converter writes it (one line, then a newline). */
export function manifestBytes(manifest: MontageManifest): Uint8Array {
  return new TextEncoder().encode(`${JSON.stringify(manifest)}\n`);
}
