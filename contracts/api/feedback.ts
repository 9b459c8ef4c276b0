import { z } from 'zod';
import { decodeViewState, MAX_VIEW_STATE_LENGTH, ViewStateError } from '../view-state';

/** Control characters other than tab and line breaks never belong in a form field. */
const CONTROL = /[\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f]/;
const line = (max: number, what: string) =>
  z
    .string(`${what} must be text.`)
    .trim()
    .max(max, `${what} is longer than ${max} characters.`)
    .refine((s) => !CONTROL.test(s) && !/[\r\n]/.test(s), `${what} must be on one line, without control characters.`);
const rank = (what: string) =>
  z
    .number(`${what} must be a number from 1 to 100.`)
    .int(`${what} must be a whole number.`)
    .min(1, `${what} must be at least 1.`)
    .max(100, `${what} must be at most 100.`);

/** `POST /api/datasets/:id/feedback`: what a reviewer submits; `view` is the serialised view state. */
export const FeedbackBody = z.object({
  name: line(200, 'Name').refine((s) => s.length > 0, 'Enter your name.'),
  email: z
    .string('Enter your email address.')
    .trim()
    .max(254, 'Email is longer than 254 characters.')
    .pipe(z.email('Enter a valid email address.')),
  phone: line(40, 'Phone').refine(
    (s) => s === '' || /^\+?[0-9 ().\-/]{3,39}$/.test(s),
    'Enter a phone number with digits, spaces, +, -, ( and ) only.',
  ),
  quality: rank('Quality rank'),
  feature: rank('Feature rank'),
  comments: z
    .string('Comments must be text.')
    .trim()
    .max(5000, 'Comments are longer than 5,000 characters.')
    .refine((s) => !CONTROL.test(s), 'Comments contain control characters.')
    .default(''),
  /** Marks of this dataset the entry cites (their ids); shown with it and highlighted when its view is opened. */
  marks: z.array(z.uuid('A cited mark is named by its id.')).max(20, 'Cite at most 20 marks.').default([]),
  view: z
    .string('The view is missing.')
    .max(MAX_VIEW_STATE_LENGTH, 'The view is too long.')
    .superRefine((text, ctx) => {
      try {
        decodeViewState(text);
      } catch (err) {
        if (!(err instanceof ViewStateError)) throw err;
        ctx.addIssue({ code: 'custom', message: `The view could not be read: ${err.message}.` });
      }
    }),
});
/** A submission after validation (trimmed, comments defaulted). */
export type NewFeedback = z.output<typeof FeedbackBody>;
/** A submission as the form sends it. */
export type FeedbackInput = z.input<typeof FeedbackBody>;

/** The `Idempotency-Key` header every submission carries. */
export const IDEMPOTENCY_KEY = /^[A-Za-z0-9_-]{8,128}$/;

/** `GET /api/datasets/:id/feedback?after=&limit=`. */
export const FeedbackListQuery = z.object({
  after: z.coerce.number().int().min(0).max(Number.MAX_SAFE_INTEGER).default(0),
  limit: z.coerce.number().int().min(1).max(500).default(200),
  /**
   * Instead of reading after a cursor: the newest N entries (oldest of them first), so a sheet can
   * show its first page before it has read everything. The answer's cursor is then 0 (read from
   * the start for the rest) and `more` says whether older entries exist.
   */
  newest: z.coerce.number().int().min(1).max(500).optional(),
});

/** One entry as the API gives it: email and phone only for clinicians and admins. */
export const FeedbackEntrySchema = z.object({
  id: z.string(),
  seq: z.number().int(),
  /** The typed name is self-declared: this is the submitting account's user name (null once deleted). */
  name: z.string(),
  account: z.string().nullable(),
  email: z.string().optional(),
  phone: z.string().optional(),
  quality: z.number().int(),
  feature: z.number().int(),
  comments: z.string(),
  view: z.string(),
  /** The ids of the marks it cites (those still there). */
  marks: z.array(z.string()),
  createdAt: z.number(),
  mine: z.boolean(),
});
export type FeedbackEntry = z.infer<typeof FeedbackEntrySchema>;

/** A page read after a cursor, with the dataset's total (so clients see deletions). */
export const FeedbackPageAnswer = z.object({
  entries: z.array(FeedbackEntrySchema),
  cursor: z.number().int(),
  total: z.number().int(),
  more: z.boolean(),
});
export type FeedbackPage = z.infer<typeof FeedbackPageAnswer>;

/** A submission's answer: 201 when made now, 200 when the key was seen (`replayed`). */
export const FeedbackCreatedAnswer = z.object({ entry: FeedbackEntrySchema, replayed: z.boolean() });

export const RankSummarySchema = z.object({
  mean: z.number().nullable(),
  /** Sample standard deviation (n − 1); null with fewer than two entries. */
  sd: z.number().nullable(),
  min: z.number().nullable(),
  max: z.number().nullable(),
});
export type RankSummary = z.infer<typeof RankSummarySchema>;

/** `GET /api/datasets/:id/feedback/summary`. */
export const FeedbackSummaryAnswer = z.object({ count: z.number().int(), quality: RankSummarySchema, feature: RankSummarySchema });
export type FeedbackSummary = z.infer<typeof FeedbackSummaryAnswer>;
