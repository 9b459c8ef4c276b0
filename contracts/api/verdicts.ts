import { z } from 'zod';
import { VERDICTS } from '../verdicts';

export { VERDICT_NAMES, VERDICTS, type Verdict } from '../verdicts';

/**
 * A reviewer's verdict on one segment of a segmentation: accept it, flag it as needing
 * correction, or reject it, with an optional comment and optionally a mark showing where. One
 * verdict per reviewer and segment: a new one replaces it (the audit log keeps each change).
 */
export const VerdictSchema = z.enum(VERDICTS, 'A verdict is accept, correct (needs correction) or reject.');

/** `PUT /api/datasets/:id/segmentations/:segmentation/segments/:value/verdict`. */
export const VerdictBody = z
  .object({
    verdict: VerdictSchema,
    comment: z
      .string()
      .trim()
      .max(2000, 'A comment is at most 2,000 characters.')
      .refine((s) => !/[\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f]/.test(s), 'The comment contains control characters.')
      .default(''),
    /** A mark of this dataset showing where (its id), or null. */
    mark: z.uuid('A mark is named by its id.').nullable().default(null),
  })
  .strict();
export type VerdictInput = z.input<typeof VerdictBody>;

export const VerdictEntrySchema = z.object({
  segmentation: z.string(),
  /** The segment's value (the segment table's `value`). */
  segment: z.number().int(),
  verdict: VerdictSchema,
  comment: z.string(),
  mark: z.string().nullable(),
  /** The reviewer's name (null: a deleted account). */
  author: z.string().nullable(),
  /** The verdict is the reader's own. */
  mine: z.boolean(),
  updatedAt: z.number(),
});
export type VerdictEntry = z.infer<typeof VerdictEntrySchema>;

/** `GET /api/datasets/:id/verdicts`: every verdict on every segmentation of the dataset. */
export const VerdictsAnswer = z.object({ verdicts: z.array(VerdictEntrySchema) });
export const VerdictAnswer = z.object({ verdict: VerdictEntrySchema });
export type VerdictList = z.infer<typeof VerdictsAnswer>;

/** `GET /api/datasets/:id/segmentations`: each segmentation's id, title and segment names, with no page URLs (the sheet's segment reviews). */
export const SegmentationNamesAnswer = z.object({
  segmentations: z.array(
    z.object({
      id: z.string(),
      title: z.string(),
      segments: z.array(z.object({ value: z.number().int(), name: z.string() })),
    }),
  ),
});
export type SegmentationNames = z.infer<typeof SegmentationNamesAnswer>;
