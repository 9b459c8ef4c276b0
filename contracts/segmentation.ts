/**
 * The segmentation contract: label pages beside a study's montage (same tile layout, same grid,
 * after reorientation), and the segment table. A segmentation is an object of its own under its
 * dataset (a study gains and loses them after it is stored), in a folder of its own.
 */
import type { z } from 'zod';
import type { LabelEncodingSchema, SegmentationManifestSchema, SegmentSchema } from './segmentation-schema';

export const LABEL_FORMAT = 'tessera-labels';
export const LABEL_VERSION = 1;
/** Codes are 16-bit at most (code 0 is no segment). */
export const MAX_SEGMENTS = 65535;
/** The most segments 8-bit label pages hold. */
export const MAX_LABEL8_SEGMENTS = 255;

// Types only, so pages that only read segmentations do not carry the schema library.
export type LabelEncoding = z.infer<typeof LabelEncodingSchema>;
export type Segment = z.infer<typeof SegmentSchema>;
export type SegmentationManifest = z.infer<typeof SegmentationManifestSchema>;

/** A segmentation's id: 24 lower-case hex digits, also its folder's name. */
export const SEGMENTATION_ID = /^[0-9a-f]{24}$/;

/** The R2 folder of a segmentation under its dataset's prefix. */
export const segmentationPrefix = (datasetPrefix: string, segmentationId: string): string => `${datasetPrefix}/labels/${segmentationId}`;

/** Every object of a segmentation: its label pages, then its manifest. */
export function segmentationFiles(m: Pick<SegmentationManifest, 'pages'>): string[] {
  return [...m.pages.map((p) => p.file), 'manifest.json'];
}

/** The encoding for `segments` segments. */
export function labelEncodingFor(segments: number): LabelEncoding {
  return segments <= MAX_LABEL8_SEGMENTS ? { kind: 'label8' } : { kind: 'label16', channels: 'rg-high-low' };
}
