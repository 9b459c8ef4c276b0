import { z } from 'zod';

export {
  MAX_START_BODY_BYTES,
  MAX_UPLOAD_OBJECT_BYTES,
  MAX_UPLOAD_SEGMENTATIONS,
  UPLOAD_OBJECT_PATH,
  UPLOAD_START_PATH,
  UPLOAD_TICKET_HEADER,
  UPLOAD_TTL_MS,
} from '../uploads';
import { MAX_UPLOAD_SEGMENTATIONS as MAX_UPLOAD_SEGMENTATIONS_LIMIT } from '../uploads';

/**
 * Uploading a study from the admin page: the admin's browser converts it (the CLI's core in a
 * worker), then starts an upload with the manifest, sends each object the manifest names with the
 * upload's ticket, and completes it; the dataset exists from then on, never half uploaded.
 */

/** `POST /api/admin/uploads`. The manifest is checked by the montage schema, and refused if it holds anything more. */
export const StartUploadBody = z.object({
  title: z.string().trim().min(1).max(200),
  description: z.string().max(10000).default(''),
  manifest: z.unknown(),
  /** Segmentations converted with the study (a label map or DICOM SEG), each checked by the segmentation schema against the montage's grid. */
  segmentations: z
    .array(z.object({ title: z.string().trim().min(1).max(200), manifest: z.unknown() }))
    .max(MAX_UPLOAD_SEGMENTATIONS_LIMIT)
    .default([]),
});

export const UploadObjectSchema = z.object({
  name: z.string(),
  bytes: z.number().int(),
  sha256: z.string(),
  contentType: z.string(),
  /** Arrived, and its size and SHA-256 matched the manifest. */
  verified: z.boolean(),
});

export const UploadSchema = z.object({
  id: z.string(),
  expiresAt: z.number(),
  objects: z.array(UploadObjectSchema),
  /** The segmentations it carries, in the order given: their label pages are the objects named `labels/<id>/…`. */
  segmentations: z.array(z.object({ id: z.string(), title: z.string() })),
  /** The dataset once completed. */
  datasetId: z.string().nullable(),
});
export type Upload = z.infer<typeof UploadSchema>;

/** A started (or resumed) upload: its ticket is shown only here. */
export const StartedUploadAnswer = z.object({ upload: UploadSchema, ticket: z.string(), resumed: z.boolean() });
export const UploadAnswer = z.object({ upload: UploadSchema });
/** `PUT /api/admin/uploads/:id/objects/:name`. */
export const ObjectVerifiedAnswer = z.object({ name: z.string(), verified: z.literal(true), remaining: z.number().int() });
