import { createHash, randomBytes } from 'node:crypto';
import { existsSync, mkdirSync, readdirSync, renameSync, rmSync, writeFileSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { boxFilter } from '../../contracts/box-filter';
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
} from '../../contracts/montage';
import { readManifest } from '../../contracts/montage-schema';
import { InputError } from './errors';
import { encodePng } from './png';
import { anteriorMip, codeAt } from './thumbnail';
import { encodeValues, type Encoded } from './quantize';
import { needsWasmCodecs, readInput } from './read-input';
import { loadCodecs } from './codecs/load-node';
import type { CodecModules } from './codecs/decode';
import { describeGeometry, toClosestCanonical } from './reorient';
import { downsample } from './resample';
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

export interface ConvertResult {
  manifest: MontageManifest;
  notes: string[];
  outDir: string;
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

/** Writes the pages of `encoded` (plans from planPages) into `dir`, named for their level. */
async function writePages(dir: string, encoded: Encoded, dims: Vec3, plans: PagePlan[], level: 'page' | 'coarse'): Promise<PageInfo[]> {
  const pages: PageInfo[] = [];
  for (const [index, plan] of plans.entries()) {
    const png = await encodePng({ width: plan.width, height: plan.height, channels: encoded.encoding.kind === 'gray16' ? 3 : 1, row: pageRows(encoded, plan, dims[0], dims[1]) });
    const file = pageFileName(index, level);
    writeFileSync(join(dir, file), png);
    pages.push({ file, sha256: createHash('sha256').update(png).digest('hex'), bytes: png.byteLength, ...plan });
  }
  return pages;
}

/**
 * The coarse level of a large volume (contracts: coarseFactor, boxFilter): the same codes
 * box-filtered, on pages of their own, for a first picture while the full pages load.
 */
async function writeCoarse(dir: string, encoded: Encoded, dims: Vec3, maxSide: number, maxPixels: number, above?: number): Promise<MontageManifest['coarse']> {
  const factor = coarseFactor(dims, above);
  if (factor === 1) return undefined;
  const small = boxFilter(codeAt(encoded.codes), dims, factor, encoded.encoding.kind === 'gray16');
  const pages = await writePages(dir, { ...encoded, codes: small.codes }, small.dims, planPages(small.dims, maxSide, maxPixels), 'coarse');
  return { dims: small.dims, pages };
}

/** The volume a reader produced, made ready for pages: RAS+ order, downsampled if asked. */
export function prepareVolume(input: string, options: ConvertOptions, limits: Limits, codecs: CodecModules | null = null): Volume {
  let volume = readInput(input, { limits, codecs, ...(options.frame !== undefined ? { frame: options.frame } : {}), ...(options.series !== undefined ? { series: options.series } : {}) });
  volume = toClosestCanonical(volume);
  if (options.maxDim !== undefined) volume = downsample(volume, options.maxDim);
  if (options.modality) {
    volume = { ...volume, modality: options.modality, unit: volume.unit || (options.modality === 'CT' ? 'HU' : '') };
  }
  return volume;
}

/**
 * Converts a volume file or DICOM folder into `outDir`: page PNGs and manifest.json. Everything is
 * written into a temporary folder beside outDir and renamed at the end, so a failure leaves nothing.
 */
export async function convert(input: string, outDir: string, options: ConvertOptions = {}): Promise<ConvertResult> {
  const limits = { ...DEFAULT_LIMITS, ...options.limits };
  const target = resolve(outDir);
  if (existsSync(target) && readdirSync(target).length > 0) throw new InputError(`${outDir} exists and is not empty; choose a new output folder`);
  if (options.maxDim !== undefined && !(Number.isInteger(options.maxDim) && options.maxDim >= 1)) throw new InputError('--max-dim must be a positive integer');
  const volume = prepareVolume(input, options, limits, needsWasmCodecs(input) ? await loadCodecs() : null);
  const encoded = encodeValues(volume, { ...(options.bits ? { bits: options.bits } : {}), ...(options.window ? { window: options.window } : {}) });
  const maxSide = options.maxPageSide ?? MAX_PAGE_SIDE;
  const maxPixels = options.maxPagePixels ?? DEFAULT_MAX_PAGE_PIXELS;
  const plans = planPages(volume.dims, maxSide, maxPixels);
  const { spacing, orientation } = describeGeometry(volume.affine);

  mkdirSync(dirname(target), { recursive: true });
  const temp = join(dirname(target), `.${basename(target)}.partial-${randomBytes(4).toString('hex')}`);
  mkdirSync(temp);
  try {
    const pages = await writePages(temp, encoded, volume.dims, plans, 'page');
    const coarse = await writeCoarse(temp, encoded, volume.dims, maxSide, maxPixels, options.coarseAbove);
    const thumb = anteriorMip(encoded.codes, volume.dims, spacing);
    const thumbPng = await encodePng({ width: thumb.width, height: thumb.height, channels: 1, row: (y, out) => out.set(thumb.pixels.subarray(y * thumb.width, (y + 1) * thumb.width)) });
    writeFileSync(join(temp, 'thumbnail.png'), thumbPng);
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
      thumbnail: { file: 'thumbnail.png', width: thumb.width, height: thumb.height, bytes: thumbPng.byteLength, sha256: createHash('sha256').update(thumbPng).digest('hex') },
    };
    // The producer holds itself to the contract the Worker and the viewer read it by.
    readManifest(manifest, maxSide);
    writeFileSync(join(temp, 'manifest.json'), `${JSON.stringify(manifest)}\n`);
    if (existsSync(target)) rmSync(target, { recursive: true });
    renameSync(temp, target);
    return { manifest, notes: [...volume.notes, ...encoded.notes], outDir: target };
  } catch (err) {
    rmSync(temp, { recursive: true, force: true });
    throw err;
  }
}
