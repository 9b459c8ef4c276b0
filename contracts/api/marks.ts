import { z } from 'zod';
import { decodeViewState, MAX_VIEW_STATE_LENGTH, ViewStateError } from '../view-state';

/**
 * Marks: what a reader points at, stored in patient space (RAS millimetres), never in screen or
 * voxel coordinates, so every view and every later reader finds the same place.
 * - point: one point with a short label, put on a slice;
 * - surface: one point on the rendered surface (the first visible point along the clicked ray);
 * - ruler: two points, its length measured in patient space;
 * - ellipse: a region on a slice: its centre and one corner of its bounding box in the slice's plane;
 * - polygon: a closed region on a slice, 3 to 64 corners in the slice's plane.
 */
export const MARK_KINDS = ['point', 'surface', 'ruler', 'ellipse', 'polygon'] as const;
export const MarkKindSchema = z.enum(MARK_KINDS);
export type MarkKind = z.infer<typeof MarkKindSchema>;
export const MarkPlaneSchema = z.enum(['axial', 'coronal', 'sagittal']);

/** How many points each kind has. */
export const MARK_POINTS: Record<MarkKind, { min: number; max: number }> = {
  point: { min: 1, max: 1 },
  surface: { min: 1, max: 1 },
  ruler: { min: 2, max: 2 },
  ellipse: { min: 2, max: 2 },
  polygon: { min: 3, max: 64 },
};
/** Regions lie on a slice and name its plane; the others need none. */
export const isRegion = (kind: MarkKind) => kind === 'ellipse' || kind === 'polygon';
/** The most marks one user may keep on one dataset. */
export const MAX_MARKS_PER_USER = 300;

const CONTROL = /[\u0000-\u001f\u007f]/;
const mm = z.number('Coordinates are numbers (mm).').finite('Coordinates are finite numbers (mm).').min(-1e5).max(1e5);
export const PatientPointSchema = z.tuple([mm, mm, mm]);
const label = z
  .string()
  .trim()
  .max(80, 'A label is at most 80 characters.')
  .refine((s) => !CONTROL.test(s), 'A label is one line without control characters.');
const note = z
  .string()
  .trim()
  .max(2000, 'A note is at most 2,000 characters.')
  .refine((s) => !/[\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f]/.test(s), 'The note contains control characters.');
const colour = z
  .string()
  .regex(/^#[0-9a-f]{6}$/i, 'A colour is #rrggbb.')
  .transform((s) => s.toLowerCase());

/** A view state as the viewer writes it, or nothing. */
const view = z
  .string()
  .max(MAX_VIEW_STATE_LENGTH, 'The view is too long.')
  .refine((text) => {
    if (text === '') return true;
    try {
      decodeViewState(text);
      return true;
    } catch (err) {
      if (err instanceof ViewStateError) return false;
      throw err;
    }
  }, 'The view could not be read.');

function checkShape(value: { kind: MarkKind; points: unknown[]; plane: string | null }, ctx: z.RefinementCtx): void {
  const { min, max } = MARK_POINTS[value.kind];
  if (value.points.length < min || value.points.length > max)
    ctx.addIssue({
      code: 'custom',
      path: ['points'],
      message: min === max ? `A ${value.kind} has ${min} point${min === 1 ? '' : 's'}.` : `A ${value.kind} has ${min} to ${max} points.`,
    });
  if (isRegion(value.kind) && !value.plane)
    ctx.addIssue({ code: 'custom', path: ['plane'], message: 'A region names the plane of its slice.' });
  if (!isRegion(value.kind) && value.plane) ctx.addIssue({ code: 'custom', path: ['plane'], message: 'Only regions lie on a plane.' });
}

/** `POST /api/datasets/:id/marks`. The id is the client's own (a UUID): sending the same mark twice makes one. */
export const MarkBody = z
  .object({
    id: z.uuid('The mark id is a UUID.'),
    kind: MarkKindSchema,
    points: z.array(PatientPointSchema).min(1).max(64),
    plane: MarkPlaneSchema.nullable().default(null),
    label: label.default(''),
    note: note.default(''),
    colour,
    /** The view the mark was made in (the serialised view state). */
    view: view.default(''),
  })
  .superRefine(checkShape);
export type NewMark = z.output<typeof MarkBody>;

/** `PATCH /api/datasets/:id/marks/:mark`: the author changes words, colour or points (the kind stays). */
export const UpdateMarkBody = z.object({
  points: z.array(PatientPointSchema).min(1).max(64).optional(),
  label: label.optional(),
  note: note.optional(),
  colour: colour.optional(),
});

export const MarkSchema = z.object({
  id: z.string(),
  kind: MarkKindSchema,
  points: z.array(z.tuple([z.number(), z.number(), z.number()])),
  plane: MarkPlaneSchema.nullable(),
  label: z.string(),
  note: z.string(),
  colour: z.string(),
  view: z.string(),
  /** The author's user name (null once the account is deleted). */
  author: z.string().nullable(),
  mine: z.boolean(),
  createdAt: z.number(),
  updatedAt: z.number(),
});
export type Mark = z.infer<typeof MarkSchema>;
export const MarkAnswer = z.object({ mark: MarkSchema });

/**
 * `GET /api/datasets/:id/marks?after=N`: without `after`, every mark; with it, the marks created or
 * changed since that cursor and the ids of those deleted since. `cursor` is where to ask from next.
 */
export const MarksAnswer = z.object({ marks: z.array(MarkSchema), deleted: z.array(z.string()), cursor: z.number().int() });
export type MarksPage = z.infer<typeof MarksAnswer>;
export const MarksQuery = z.object({ after: z.coerce.number().int().min(0).max(Number.MAX_SAFE_INTEGER).optional() });
