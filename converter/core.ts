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
  planPages,
  type MontageManifest,
  type Vec3,
} from '../contracts/montage';
import type { CodecModules } from './codecs/decode';
import { InputError } from './errors';
import { JS_INFLATERS, type Inflaters } from './inflate';
import { manifestBytes, writePages, type MontageFile, type PageWriter } from './pages';

export type { MontageFile } from './pages';
import { encodePng, pakoSegment, type DeflateSegment } from './png';
import { encodeValues } from './quantize';
import { needsWasmCodecs, readInput } from './read-input';
import { describeGeometry, toClosestCanonical } from './reorient';
import { downsample } from './resample';
import type { InputSource } from './source';
import { anteriorMip, codeAt } from './thumbnail';
import { DEFAULT_LIMITS, type Limits, type Volume } from './volume';
import { isDicomSeg, readDicomSeg, segNeedsCodecs } from './labels/dicom-seg';
import { fileOf, maskFiles, readMasks } from './labels/masks';
import { isRtStruct, readRtStruct } from './labels/rtstruct';
import { isSlicerSegmentation, readSlicerSegmentation } from './labels/slicer-seg';
import { isNrrd, MAX_NRRD_HEADER, nrrdKeys, readNrrdImage } from './readers/nrrd';
import { prepareSegmentation, writeSegmentation, type LabelInput, type PreparedSegmentation } from './labels/segmentation';
import { readWhole } from './source';
import type { SegmentationManifest } from '../contracts/segmentation';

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

/** Where the k-th label map's files go among a conversion's files: `labels/1/…`, `labels/2/…`. */
export const labelFolder = (index: number): string => `labels/${index + 1}`;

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
  /** One for each label map given, in their order (written under labelFolder(k)). */
  segmentations: SegmentationManifest[];
  notes: string[];
}

/** The volume a reader produced, in RAS+ order at full resolution, with the modality given. */
export function readStudy(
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
  if (options.modality) {
    volume = { ...volume, modality: options.modality, unit: volume.unit || (options.modality === 'CT' ? 'HU' : '') };
  }
  return volume;
}

/** The volume a reader produced, made ready for pages: RAS+ order, downsampled if asked. */
export function prepareVolume(
  source: InputSource,
  options: ConvertOptions,
  limits: Limits,
  codecs: CodecModules | null = null,
  inflaters: Inflaters = JS_INFLATERS,
): Volume {
  const volume = readStudy(source, options, limits, codecs, inflaters);
  return options.maxDim !== undefined ? downsample(volume, options.maxDim) : volume;
}

/** A label map to convert with the study: its input, and the text of a names file beside it. */
export interface LabelSource {
  source: InputSource;
  names?: string;
}

/** Whether a label source needs the WebAssembly codecs: a DICOM SEG whose frames are JPEG 2000, JPEG-LS, ... */
export function labelNeedsCodecs(label: LabelSource): boolean {
  const file = label.source.kind === 'file' ? label.source.file : undefined;
  if (!file) return false;
  const head = file.read(0, Math.min(file.size, 64 * 1024));
  return isDicomSeg(head) && segNeedsCodecs(head);
}

/**
 * A label source read: a folder of masks; a DICOM SEG or an RT structure set placed on `study`
 * (they need one); a 3D Slicer segmentation; or a label map as a volume (any reader's format; its
 * values must be integers) with its names file or its own label table.
 */
export function readLabels(
  label: LabelSource,
  limits: Limits,
  inflaters: Inflaters,
  study: Volume | null,
  codecs: CodecModules | null = null,
): LabelInput {
  const file = label.source.kind === 'file' ? label.source.file : undefined;
  const ignored = (what: string) =>
    label.names !== undefined ? [`the names file was not used: the ${what} names and colours its segments`] : [];
  const masks = maskFiles(label.source);
  // A folder of one volume file is that label map.
  if (masks?.length === 1) return readLabels({ ...label, source: fileOf(label.source, masks[0]!) }, limits, inflaters, study, codecs);
  if (masks) {
    const merged = readMasks(label.source, masks, limits, inflaters);
    const unused = label.names !== undefined ? ['the names file was not used: each mask is named by its file'] : [];
    return { volume: merged.volume, table: merged.table, notes: [...merged.notes, ...unused] };
  }
  // What the file is, from its first bytes (a NRRD header's whole length at most).
  const head = file?.read(0, Math.min(file.size, MAX_NRRD_HEADER));
  if (file && head && isRtStruct(head)) {
    const rt = readRtStruct(readWhole(file, limits), study, limits);
    return { volume: rt.volume, table: rt.table, notes: [...rt.notes, ...ignored('RT structure set')] };
  }
  if (file && head && isDicomSeg(head)) {
    const seg = readDicomSeg(readWhole(file, limits), study, limits, codecs);
    return { volume: seg.volume, table: seg.table, source: 'dicom-seg', notes: [...seg.notes, ...ignored('DICOM SEG')] };
  }
  if (file && head && isNrrd(head) && isSlicerSegmentation(nrrdKeys(head))) {
    const image = readNrrdImage(readWhole(file, limits), { source: label.source, file, limits, inflaters }, true);
    const seg = readSlicerSegmentation(image);
    return { volume: seg.volume, table: seg.table, notes: [...seg.notes, ...ignored('3D Slicer segmentation')] };
  }
  const volume = readInput(label.source, { limits, inflaters, codecs: null });
  if (label.names !== undefined) {
    const unused = volume.labelTable
      ? ["the label map's own label table (a NIfTI extension) was not used: the names file names its labels"]
      : [];
    return { volume, names: label.names, notes: unused };
  }
  if (volume.labelTable)
    return { volume, table: volume.labelTable, notes: ["names and colours from the label map's own label table (a NIfTI extension)"] };
  return { volume };
}

/** A label source placed and measured on `study` (full resolution), or on its own grid without one. */
export function prepareLabels(
  label: LabelSource,
  study: Volume | null,
  limits: Limits,
  inflaters: Inflaters = JS_INFLATERS,
  codecs: CodecModules | null = null,
): PreparedSegmentation {
  return prepareSegmentation(readLabels(label, limits, inflaters, study, codecs), study);
}

/**
 * Converts an input into a montage, handing each file to `hooks.write` as it is made (the pages,
 * the coarse pages, the thumbnail, each label map's pages and manifest, then manifest.json). The manifest is not checked against its
 * schema here (that library stays out of the browser): the CLI checks what it writes, the Worker
 * what it is sent.
 */
export async function convertSource(
  source: InputSource,
  options: ConvertOptions,
  platform: Platform,
  hooks: CoreHooks,
  labels: LabelSource[] = [],
): Promise<CoreResult> {
  const limits = { ...DEFAULT_LIMITS, ...options.limits };
  if (options.maxDim !== undefined && !(Number.isInteger(options.maxDim) && options.maxDim >= 1))
    throw new InputError('--max-dim must be a positive integer');
  const codecs = needsWasmCodecs(source) ? await platform.loadCodecs() : null;
  const full = readStudy(source, options, limits, codecs, platform.inflaters);
  // Segments are measured on the full-resolution grid, with the source's stored values.
  const labelCodecs = labels.some(labelNeedsCodecs) ? (codecs ?? (await platform.loadCodecs())) : null;
  const prepared = labels.map((label) => prepareLabels(label, full, limits, platform.inflaters, labelCodecs));
  const volume = options.maxDim !== undefined ? downsample(full, options.maxDim) : full;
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
  const sixteen = encoded.encoding.kind === 'gray16';
  const gray16 = encoded.encoding.kind === 'gray16' && encoded.encoding.channels === 'gray-16bit';
  const pages = await writePages(
    writer,
    { codes: encoded.codes, sixteen, gray16 },
    volume.dims,
    planPages(volume.dims, maxSide, maxPixels),
    'page',
  );
  // The coarse level of a large volume (contracts: coarseFactor, boxFilter): the same codes
  // box-filtered, on pages of their own, for a first picture while the full pages load.
  let coarse: MontageManifest['coarse'];
  const factor = coarseFactor(volume.dims, options.coarseAbove);
  if (factor > 1) {
    const small = boxFilter(codeAt(encoded.codes), volume.dims, factor, encoded.encoding.kind === 'gray16');
    const coarsePages = await writePages(
      { deflate: platform.deflate, write: hooks.write },
      { codes: small.codes, sixteen, gray16 },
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
  const segmentations: SegmentationManifest[] = [];
  for (const [index, segmentation] of prepared.entries()) {
    const io = { deflate: platform.deflate, write: hooks.write, maxSide, maxPixels };
    segmentations.push(await writeSegmentation(segmentation, volume.dims, labelFolder(index), io));
  }
  await hooks.write({ name: 'manifest.json', bytes: manifestBytes(manifest) });
  return { manifest, segmentations, notes: [...volume.notes, ...encoded.notes] };
}
