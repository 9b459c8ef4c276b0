import { z } from 'zod';
import type { Encoding } from '../montage';
import { MontageManifestSchema } from '../montage-schema';
import { SegmentationManifestSchema } from '../segmentation-schema';

const vec3OrNull = z.tuple([z.number(), z.number(), z.number()]).nullable();

/** What a dataset list shows: never the storage prefix. */
export const DatasetSummarySchema = z.object({
  id: z.string(),
  title: z.string(),
  description: z.string(),
  modality: z.string(),
  dims: vec3OrNull,
  spacing: vec3OrNull,
  encoding: z.enum(['gray8', 'gray16'] satisfies Encoding['kind'][]).nullable(),
  createdAt: z.number(),
  updatedAt: z.number(),
});
export type DatasetSummary = z.infer<typeof DatasetSummarySchema>;

/** `GET /api/datasets`: each with a signed URL of its anterior MIP thumbnail, when it has one. */
export const DatasetListAnswer = z.object({
  datasets: z.array(
    DatasetSummarySchema.extend({ thumbnail: z.object({ url: z.string(), width: z.number(), height: z.number() }).nullable() }),
  ),
});
export type DatasetList = z.infer<typeof DatasetListAnswer>;
export type DatasetListItem = DatasetList['datasets'][number];

const SignedFiles = z.array(z.object({ file: z.string(), url: z.string() }));

/** A segmentation of a dataset as the viewer gets it: its manifest and signed URLs of its label pages. */
export const SegmentationEntrySchema = z.object({
  id: z.string(),
  title: z.string(),
  createdAt: z.number(),
  manifest: SegmentationManifestSchema,
  pages: SignedFiles,
});
export type SegmentationEntry = z.infer<typeof SegmentationEntrySchema>;

/** `GET /api/datasets/:id`: the manifest and freshly signed URLs of its files, and its segmentations'. */
export const DatasetAnswer = z.object({
  dataset: DatasetSummarySchema,
  manifest: MontageManifestSchema,
  /** Every page's URL, the coarse level's (when the manifest has one) after the full resolution's. */
  pages: SignedFiles,
  manifestUrl: z.string(),
  /** Oldest first. */
  segmentations: z.array(SegmentationEntrySchema),
  expiresAt: z.number(),
});
export type DatasetDetail = z.infer<typeof DatasetAnswer>;
