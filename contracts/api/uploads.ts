import { z } from 'zod';

/**
 * Uploading a study from the admin page: the admin's browser converts it (the CLI's core in a
 * worker), then starts an upload with the manifest, sends each object the manifest names with the
 * upload's ticket, and completes it; the dataset exists from then on, never half uploaded.
 */

/** The header each object and the completion carry the upload's ticket in. */
export const UPLOAD_TICKET_HEADER = 'X-Upload-Ticket';
/** How long an upload and its ticket live; an unfinished one is removed, objects and all, after it. */
export const UPLOAD_TTL_MS = 6 * 3600_000;
/** The largest object (a page) an upload takes: a 4096² RGB page, uncompressible, with room to spare. */
export const MAX_UPLOAD_OBJECT_BYTES = 64 * 1024 * 1024;
/** The largest body that starts an upload (the manifest: a long histogram and thousands of pages). */
export const MAX_START_BODY_BYTES = 2 * 1024 * 1024;
/** The path an object is sent to (PUT, its bytes as the body): the only API path that takes a non-JSON body. */
export const UPLOAD_OBJECT_PATH = /^\/api\/admin\/uploads\/[A-Za-z0-9-]{1,64}\/objects\/[a-z0-9.-]{1,40}$/;
/** The path an upload starts at (POST, a JSON body larger than the API's usual). */
export const UPLOAD_START_PATH = '/api/admin/uploads';

/** `POST /api/admin/uploads`. The manifest is checked by the montage schema, and refused if it holds anything more. */
export const StartUploadBody = z.object({
  title: z.string().trim().min(1).max(200),
  description: z.string().max(10000).default(''),
  manifest: z.unknown(),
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
  /** The dataset once completed. */
  datasetId: z.string().nullable(),
});
export type Upload = z.infer<typeof UploadSchema>;

/** A started (or resumed) upload: its ticket is shown only here. */
export const StartedUploadAnswer = z.object({ upload: UploadSchema, ticket: z.string(), resumed: z.boolean() });
export const UploadAnswer = z.object({ upload: UploadSchema });
/** `PUT /api/admin/uploads/:id/objects/:name`. */
export const ObjectVerifiedAnswer = z.object({ name: z.string(), verified: z.literal(true), remaining: z.number().int() });
