/**
 * A segmentation's manifest as a schema: label pages beside a study's montage, on the montage's
 * grid, with the table of segments. One definition for the converter that writes it, the Worker
 * that registers and serves it, and the viewer that reads it (its types: segmentation.ts).
 */
import { z } from 'zod';
import { checkPages, LayoutError, MAX_PAGE_SIDE, type Vec3 } from './montage';
import { PageInfoSchema } from './montage-schema';
import { LABEL_FORMAT, LABEL_VERSION, MAX_SEGMENTS, segmentationFiles } from './segmentation';

const vec3 = z.tuple([z.number(), z.number(), z.number()]);
const byte = z.number().int().min(0).max(255);

/** How a label page holds a voxel's code: code 0 is no segment, code k is `segments[k - 1]`. */
export const LabelEncodingSchema = z.discriminatedUnion('kind', [
  /** Up to 255 segments: the code in one gray byte. */
  z.object({ kind: z.literal('label8') }),
  /** Up to 65,535 segments: R = code >> 8, G = code & 255 (as gray16 pages). */
  z.object({ kind: z.literal('label16'), channels: z.literal('rg-high-low') }),
]);

/** One segment: what it is, how it is drawn, and what it measures on the study's full-resolution grid. */
export const SegmentSchema = z.object({
  /** The value the source gave it (a label map's integer, a SEG's segment number). */
  value: z
    .number()
    .int()
    .min(-(2 ** 31))
    .max(2 ** 32 - 1),
  name: z.string().min(1).max(120),
  /** sRGB, 0..255 each. */
  colour: z.tuple([byte, byte, byte]),
  /** What the segment is (a SEG's segmented property type), when the source says. */
  property: z.string().max(120).optional(),
  voxels: z.number().int().min(0),
  volumeMl: z.number().min(0),
  /** RAS mm; null for a segment with no voxel. */
  centroidRas: vec3.nullable(),
  /** The RAS mm box its voxels fill (outer faces); null when it has none. */
  box: z.object({ min: vec3, max: vec3 }).nullable(),
  /** Mean and standard deviation of the study's values inside, in the study's unit; null without voxels. */
  mean: z.number().nullable(),
  sd: z.number().nullable(),
});

export const SegmentationManifestSchema = z.object({
  format: z.literal(LABEL_FORMAT),
  version: z.literal(LABEL_VERSION),
  /** The montage's dims: the label pages lie on its grid, voxel for voxel. */
  dims: vec3,
  encoding: LabelEncodingSchema,
  /** The study's unit of `mean` and `sd` ('HU' for CT, '' when it has none). */
  unit: z.string().max(32),
  source: z.enum(['labelmap', 'dicom-seg']),
  segments: z.array(SegmentSchema).min(1).max(MAX_SEGMENTS),
  pages: z.array(PageInfoSchema).min(1).max(4096),
  /** Things a reader should know (resampled from another grid, a fractional SEG thresholded, ...). */
  notes: z.array(z.string().max(300)).max(20),
});

export type SegmentationManifestShape = z.infer<typeof SegmentationManifestSchema>;

/**
 * A segmentation manifest from untrusted JSON, checked against its study's dims when given:
 * the schema, the page arithmetic, codes that fit the encoding, distinct values.
 */
export function readSegmentationManifest(value: unknown, studyDims?: Vec3, maxSide = MAX_PAGE_SIDE): SegmentationManifestShape {
  const parsed = SegmentationManifestSchema.safeParse(value);
  if (!parsed.success) {
    const issue = parsed.error.issues[0]!;
    throw new LayoutError(
      `the segmentation is not a ${LABEL_FORMAT} v${LABEL_VERSION} manifest (${issue.path.join('.') || 'top level'}: ${issue.message})`,
    );
  }
  const m = parsed.data;
  checkPages(m, maxSide);
  if (m.pages.some((p) => !p.file.startsWith('page-'))) throw new LayoutError('label pages must be named page-NNN.png');
  if (studyDims && m.dims.some((n, a) => n !== studyDims[a])) {
    throw new LayoutError(`the segmentation's grid ${m.dims.join('×')} is not the study's ${studyDims.join('×')}`);
  }
  if (m.encoding.kind === 'label8' && m.segments.length > 255) throw new LayoutError('8-bit label pages hold at most 255 segments');
  if (new Set(m.segments.map((s) => s.value)).size !== m.segments.length) throw new LayoutError('two segments share one value');
  const files = segmentationFiles(m);
  if (new Set(files).size !== files.length) throw new LayoutError('the segmentation names one file twice');
  return m;
}
