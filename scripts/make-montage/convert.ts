import { randomBytes } from 'node:crypto';
import { existsSync, mkdirSync, readdirSync, readFileSync, renameSync, rmSync, writeFileSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { DEFAULT_MAX_PAGE_PIXELS, MAX_PAGE_SIDE, type MontageManifest } from '../../contracts/montage';
import { readManifest } from '../../contracts/montage-schema';
import {
  convertSource,
  prepareVolume as prepareFrom,
  labelNeedsCodecs,
  prepareLabels,
  readStudy,
  type ConvertOptions,
  type LabelSource,
} from '../../converter/core';
import { writeSegmentation } from '../../converter/labels/segmentation';
import { checkStoredGrid } from '../../converter/labels/stored-grid';
import { readSegmentationManifest } from '../../contracts/segmentation-schema';
import type { Segment, SegmentationManifest } from '../../contracts/segmentation';
import { DEFAULT_LIMITS } from '../../converter/volume';
import { needsWasmCodecs } from '../../converter/read-input';
import { InputError } from '../../converter/errors';
import type { InputSource } from '../../converter/source';
import { nodeSource } from './node/input';
import { NODE_PLATFORM } from './node/platform';
import type { Limits, Volume } from '../../converter/volume';
import type { CodecModules } from '../../converter/codecs/decode';

export type { ConvertOptions } from '../../converter/core';

export interface ConvertResult {
  manifest: MontageManifest;
  segmentations: SegmentationManifest[];
  notes: string[];
  outDir: string;
}

/** A path's volume, made ready for pages (core.prepareVolume over the file system). */
export function prepareVolume(input: string, options: ConvertOptions, limits: Limits, codecs: CodecModules | null = null): Volume {
  return prepareFrom(nodeSource(input), options, limits, codecs, NODE_PLATFORM.inflaters);
}

/**
 * Converts a volume file or DICOM folder into `outDir`: page PNGs and manifest.json (the core,
 * core.ts, over the file system and node:zlib). Everything is written into a temporary folder
 * beside outDir and renamed at the end, so a failure leaves nothing.
 */
/** A label map on disk, with its names file (ITK-SNAP, 3D Slicer or JSON) if one is given. */
export interface LabelFiles {
  labels: string;
  names?: string;
}

/** The label maps' sources, their names files read as text. */
function labelSources(labels: LabelFiles[]): LabelSource[] {
  return labels.map((l) => {
    if (l.names === undefined) return { source: nodeSource(l.labels) };
    let names: string;
    try {
      names = readFileSync(l.names, 'utf8');
    } catch {
      throw new InputError(`${basename(l.names)} does not exist or cannot be read`);
    }
    return { source: nodeSource(l.labels), names };
  });
}

export async function convert(
  input: string | InputSource,
  outDir: string,
  options: ConvertOptions = {},
  labels: LabelFiles[] = [],
): Promise<ConvertResult> {
  const target = resolve(outDir);
  if (existsSync(target) && readdirSync(target).length > 0)
    throw new InputError(`${outDir} exists and is not empty; choose a new output folder`);
  const source = typeof input === 'string' ? nodeSource(input) : input;
  const layers = labelSources(labels);
  mkdirSync(dirname(target), { recursive: true });
  const temp = join(dirname(target), `.${basename(target)}.partial-${randomBytes(4).toString('hex')}`);
  mkdirSync(temp);
  try {
    const maxSide = options.maxPageSide ?? MAX_PAGE_SIDE;
    const { manifest, segmentations, notes } = await convertSource(
      source,
      options,
      NODE_PLATFORM,
      {
        write: ({ name, bytes }) => {
          // The producer holds itself to the contracts the Worker and the viewer read by.
          const json = () => JSON.parse(new TextDecoder().decode(bytes));
          if (name === 'manifest.json') readManifest(json(), maxSide);
          else if (name.endsWith('/manifest.json')) readSegmentationManifest(json(), undefined, maxSide);
          mkdirSync(dirname(join(temp, name)), { recursive: true });
          writeFileSync(join(temp, name), bytes);
        },
      },
      layers,
    );
    if (existsSync(target)) rmSync(target, { recursive: true });
    renameSync(temp, target);
    return { manifest, segmentations, notes, outDir: target };
  } catch (err) {
    rmSync(temp, { recursive: true, force: true });
    throw err;
  }
}

/** The WebAssembly codecs, where a label source needs them (a DICOM SEG in JPEG 2000, say). */
const labelCodecs = async (label: LabelSource) => (labelNeedsCodecs(label) ? await NODE_PLATFORM.loadCodecs() : null);

/**
 * The segment table of a label map (`--list-segments`): on its own grid, or placed on a study's
 * full-resolution grid (`--grid`), where mean and SD come from the study's values.
 */
export async function listSegments(
  labels: LabelFiles,
  grid?: string,
  options: ConvertOptions = {},
): Promise<{ segments: Segment[]; notes: string[] }> {
  const [layer] = labelSources([labels]);
  let study: Volume | null = null;
  if (grid !== undefined) {
    const source = nodeSource(grid);
    const codecs = needsWasmCodecs(source) ? await NODE_PLATFORM.loadCodecs() : null;
    study = readStudy(source, options, DEFAULT_LIMITS, codecs, NODE_PLATFORM.inflaters);
  }
  const prepared = prepareLabels(layer!, study, DEFAULT_LIMITS, NODE_PLATFORM.inflaters, await labelCodecs(layer!));
  return { segments: prepared.segments, notes: prepared.notes };
}

/**
 * A label map converted for a stored dataset (`dataset:labels add`): the study given again is
 * checked against the stored geometry (checkStoredGrid), the labels placed and measured on it at
 * full resolution, then written on the stored grid into `outDir` (pages, then manifest.json).
 */
export async function convertLabelsFor(
  stored: MontageManifest,
  labels: LabelFiles,
  grid: string,
  outDir: string,
): Promise<SegmentationManifest> {
  const [layer] = labelSources([labels]);
  const source = nodeSource(grid);
  const codecs = needsWasmCodecs(source) ? await NODE_PLATFORM.loadCodecs() : null;
  const study = readStudy(source, {}, DEFAULT_LIMITS, codecs, NODE_PLATFORM.inflaters);
  checkStoredGrid(stored, study);
  const prepared = prepareLabels(layer!, study, DEFAULT_LIMITS, NODE_PLATFORM.inflaters, await labelCodecs(layer!));
  mkdirSync(outDir, { recursive: true });
  const io = {
    deflate: NODE_PLATFORM.deflate,
    write: ({ name, bytes }: { name: string; bytes: Uint8Array }) => writeFileSync(join(outDir, basename(name)), bytes),
    maxSide: MAX_PAGE_SIDE,
    maxPixels: DEFAULT_MAX_PAGE_PIXELS,
  };
  const manifest = await writeSegmentation(prepared, stored.dims, '.', io);
  readSegmentationManifest(manifest, stored.dims);
  return manifest;
}
