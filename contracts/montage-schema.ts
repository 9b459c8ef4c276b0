/**
 * The montage manifest as a schema: the one definition the converter writes by, the Worker
 * registers by and serves, and the manifest's types (montage.ts) are inferred from.
 */
import { z } from 'zod';
import {
  checkPages,
  LayoutError,
  MANIFEST_FORMAT,
  MANIFEST_VERSION,
  MAX_PAGE_SIDE,
  montageFiles,
  PAGE_FILE,
  type MontageManifest,
} from './montage';

const vec3 = z.tuple([z.number(), z.number(), z.number()]);

/** 8-bit: one gray channel holding a window of the physical range. 16-bit: stored integers kept exactly. */
export const EncodingSchema = z.discriminatedUnion('kind', [
  z.object({ kind: z.literal('gray8') }),
  /**
   * The 16-bit stored value v (0..65535), on 'gray-16bit' pages as one 16-bit gray PNG sample (what
   * the converter writes), on 'rg-high-low' pages (montages converted before) split as
   * R = v >> 8 (high byte), G = v & 255 (low byte), B = 0.
   */
  z.object({ kind: z.literal('gray16'), channels: z.enum(['gray-16bit', 'rg-high-low']) }),
]);

/** Stored value → physical value: physical = stored * slope + intercept. */
export const ValueMappingSchema = z.object({
  slope: z.number(),
  intercept: z.number(),
  /** Physical unit, e.g. 'HU' for CT; '' when the scanner gives none (most MR). */
  unit: z.string().max(32),
  /** For gray8: the physical window [lo, hi] mapped onto bytes 0..255, and how it was chosen
   * ('range': the stored integers fit in a byte, so the 8-bit page is exact). */
  window: z.object({ lo: z.number(), hi: z.number(), source: z.enum(['given', 'histogram', 'range']) }).optional(),
});

export const HistogramSchema = z.object({
  /** Physical value at the left edge of bin 0 and the right edge of the last bin. */
  min: z.number(),
  max: z.number(),
  counts: z.array(z.number().int().min(0)).max(65536),
});

export const OrientationSchema = z.object({
  /** Patient coordinate system of directions and origin (DICOM's LPS or NIfTI's RAS, said here). */
  frame: z.literal('RAS'),
  /** Unit direction cosines of the voxel x, y and z axes in that frame. */
  axes: z.tuple([vec3, vec3, vec3]),
  /** Position in mm of voxel (0, 0, 0)'s centre. */
  origin: vec3,
});

export const PageInfoSchema = z.object({
  file: z.string().regex(PAGE_FILE),
  sha256: z.string().regex(/^[0-9a-f]{64}$/),
  bytes: z.number().int().min(1),
  firstSlice: z.number().int().min(0),
  sliceCount: z.number().int().min(1),
  columns: z.number().int().min(1),
  rows: z.number().int().min(1),
  width: z.number().int().min(1),
  height: z.number().int().min(1),
});

/** The manifest: one schema for the converter that writes it, the Worker that registers it and the viewer that reads it. */
export const MontageManifestSchema = z.object({
  format: z.literal(MANIFEST_FORMAT),
  version: z.literal(MANIFEST_VERSION),
  dims: vec3,
  spacing: vec3,
  orientation: OrientationSchema,
  modality: z.string().max(16),
  encoding: EncodingSchema,
  value: ValueMappingSchema,
  histogram: HistogramSchema,
  /** Present when the source was lossy-compressed (the codec's name): the voxels may differ from the original acquisition. */
  lossyCompression: z.string().max(80).optional(),
  pages: z.array(PageInfoSchema).min(1).max(4096),
  /**
   * Optional: the same volume box-filtered to a few million voxels (dims; pages named coarse-NNN),
   * over the same box (coarseGeometry), for a first picture while the pages load. Old manifests have none.
   */
  coarse: z.object({ dims: vec3, pages: z.array(PageInfoSchema).min(1).max(64) }).optional(),
  /** Optional: a small grey anterior MIP (8-bit PNG) for lists; renderers ignore it. */
  thumbnail: z
    .object({
      file: z.literal('thumbnail.png'),
      width: z.number().int().min(1),
      height: z.number().int().min(1),
      bytes: z.number().int().min(1),
      sha256: z.string().regex(/^[0-9a-f]{64}$/),
    })
    .optional(),
});

/**
 * A manifest from untrusted JSON (an R2 object, an upload, an API answer): the schema, then the
 * page arithmetic. Throws LayoutError with the first problem in plain words.
 */
export function readManifest(value: unknown, maxSide = MAX_PAGE_SIDE): MontageManifest {
  const parsed = MontageManifestSchema.safeParse(value);
  if (!parsed.success) {
    const issue = parsed.error.issues[0]!;
    throw new LayoutError(
      `the manifest is not a ${MANIFEST_FORMAT} v${MANIFEST_VERSION} manifest (${issue.path.join('.') || 'top level'}: ${issue.message})`,
    );
  }
  checkPages(parsed.data, maxSide);
  const { coarse } = parsed.data;
  if (coarse) {
    checkPages(coarse, maxSide);
    if (coarse.dims.some((n, a) => n > parsed.data.dims[a]!)) throw new LayoutError('the coarse level is larger than the volume');
    if (coarse.pages.some((p) => !p.file.startsWith('coarse-')) || parsed.data.pages.some((p) => !p.file.startsWith('page-'))) {
      throw new LayoutError('page files must be named page-NNN.png, coarse pages coarse-NNN.png');
    }
  }
  const files = montageFiles(parsed.data);
  if (new Set(files).size !== files.length) throw new LayoutError('the manifest names one file twice');
  return parsed.data;
}

/** Whether a parsed value holds exactly what the schema kept: no field more, anywhere (nothing of a patient's header rides along). */
export function sameShape(given: unknown, kept: unknown): boolean {
  if (Array.isArray(given) || Array.isArray(kept))
    return Array.isArray(given) && Array.isArray(kept) && given.length === kept.length && given.every((v, i) => sameShape(v, kept[i]));
  if (given && kept && typeof given === 'object' && typeof kept === 'object') {
    const a = Object.keys(given);
    return (
      a.length === Object.keys(kept).length &&
      a.every((k) => Object.hasOwn(kept, k) && sameShape((given as Record<string, unknown>)[k], (kept as Record<string, unknown>)[k]))
    );
  }
  return Object.is(given, kept);
}
