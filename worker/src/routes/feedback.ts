import type { Context, Hono } from 'hono';
import { z } from 'zod';
import { decodeViewState, MAX_VIEW_STATE_LENGTH, ViewStateError } from '../../../site/src/viewer/view-state';
import type { AppEnv } from '../app-env';
import { auditStatement } from '../audit';
import { define } from '../auth/policy';
import { atLeast } from '../auth/roles';
import { csvTable } from '../csv';
import { allFeedback, feedbackAfter, feedbackById, feedbackSummary, insertFeedback, sameSubmission, type FeedbackRow } from '../db/feedback';
import { ApiError } from '../errors';
import { idParam, readJson } from '../http/guards';

/** Control characters other than tab and line breaks never belong in a form field. */
const CONTROL = /[\u0000-\u0008\u000b\u000c\u000e-\u001f\u007f]/;
const line = (max: number, what: string) =>
  z
    .string(`${what} must be text.`)
    .trim()
    .max(max, `${what} is longer than ${max} characters.`)
    .refine((s) => !CONTROL.test(s) && !/[\r\n]/.test(s), `${what} must be on one line, without control characters.`);
const rank = (what: string) => z.number(`${what} must be a number from 1 to 100.`).int(`${what} must be a whole number.`).min(1, `${what} must be at least 1.`).max(100, `${what} must be at most 100.`);

const FeedbackBody = z.object({
  name: line(200, 'Name').refine((s) => s.length > 0, 'Enter your name.'),
  email: z.string('Enter your email address.').trim().max(254, 'Email is longer than 254 characters.').pipe(z.email('Enter a valid email address.')),
  phone: line(40, 'Phone').refine((s) => s === '' || /^\+?[0-9 ().\-/]{3,39}$/.test(s), 'Enter a phone number with digits, spaces, +, -, ( and ) only.'),
  quality: rank('Quality rank'),
  feature: rank('Feature rank'),
  comments: z
    .string('Comments must be text.')
    .trim()
    .max(5000, 'Comments are longer than 5,000 characters.')
    .refine((s) => !CONTROL.test(s), 'Comments contain control characters.')
    .default(''),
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

const IDEMPOTENCY_KEY = /^[A-Za-z0-9_-]{8,128}$/;
const ListQuery = z.object({
  after: z.coerce.number().int().min(0).max(Number.MAX_SAFE_INTEGER).default(0),
  limit: z.coerce.number().int().min(1).max(500).default(200),
});

/** What a caller may see of an entry: viewers never get email or phone. */
function entryFor(row: FeedbackRow, contact: boolean, userId: string) {
  return {
    id: row.id,
    seq: row.seq,
    name: row.name,
    ...(contact ? { email: row.email, phone: row.phone } : {}),
    quality: row.quality,
    feature: row.feature,
    comments: row.comments,
    view: row.view_state,
    createdAt: row.created_at,
    mine: row.user_id === userId,
  };
}

const seesContact = (c: Context<AppEnv>) => atLeast(c.var.session.user.role, 'clinician');

/**
 * Per-dataset feedback: submit (clinicians and admins with a grant; idempotent by key), read after
 * a cursor (live updates by polling), CSV export, rank summary, and deletion by admins (audited).
 */
export function feedbackRoutes(app: Hono<AppEnv>): void {
  define(app, 'POST', '/api/datasets/:id/feedback', { access: 'role', role: 'clinician', dataset: true }, async (c) => {
    const key = c.req.header('Idempotency-Key') ?? '';
    if (!IDEMPOTENCY_KEY.test(key)) throw new ApiError(400, 'idempotency_key_required', 'Send an Idempotency-Key header of 8 to 128 letters, digits, - or _.');
    const body = await readJson(c, FeedbackBody);
    const { user } = c.var.session;
    const { row, created } = await insertFeedback(c.env.DB, idParam(c), user.id, key, body);
    if (!created && !sameSubmission(row, user.id, body)) {
      throw new ApiError(409, 'idempotency_conflict', 'This submission key was already used for a different entry. Reload the page and submit again.');
    }
    return c.json({ entry: entryFor(row, true, user.id), replayed: !created }, created ? 201 : 200);
  });

  define(app, 'GET', '/api/datasets/:id/feedback', { access: 'role', role: 'viewer', dataset: true }, async (c) => {
    const query = ListQuery.safeParse(c.req.query());
    if (!query.success) throw new ApiError(400, 'invalid_request', 'after must be a cursor (a whole number) and limit 1 to 500.');
    const { rows, total } = await feedbackAfter(c.env.DB, idParam(c), query.data.after, query.data.limit);
    const contact = seesContact(c);
    const cursor = rows.length ? rows[rows.length - 1]!.seq : query.data.after;
    return c.json({ entries: rows.map((r) => entryFor(r, contact, c.var.session.user.id)), cursor, total, more: rows.length === query.data.limit });
  });

  define(app, 'GET', '/api/datasets/:id/feedback.csv', { access: 'role', role: 'viewer', dataset: true }, async (c) => {
    const id = idParam(c);
    const contact = seesContact(c);
    const rows = await allFeedback(c.env.DB, id);
    const header = ['time (UTC)', 'name', ...(contact ? ['email', 'phone'] : []), 'quality rank', 'feature rank', 'comments', 'view'];
    const origin = new URL(c.req.url).origin;
    const table = rows.map((r) => [
      new Date(r.created_at).toISOString(),
      r.name,
      ...(contact ? [r.email, r.phone] : []),
      r.quality,
      r.feature,
      r.comments,
      `${origin}/viewer/?id=${encodeURIComponent(id)}#${r.view_state}`,
    ]);
    return c.body(csvTable(header, table), 200, {
      'Content-Type': 'text/csv; charset=utf-8',
      'Content-Disposition': `attachment; filename="feedback-${id}.csv"`,
      'Cache-Control': 'no-store',
    });
  });

  define(app, 'GET', '/api/datasets/:id/feedback/summary', { access: 'role', role: 'viewer', dataset: true }, async (c) => c.json(await feedbackSummary(c.env.DB, idParam(c))));

  define(app, 'DELETE', '/api/datasets/:id/feedback/:entry', { access: 'role', role: 'admin', dataset: true }, async (c) => {
    const datasetId = idParam(c);
    const entryId = idParam(c, 'entry');
    const row = await feedbackById(c.env.DB, datasetId, entryId);
    if (!row) throw new ApiError(404, 'not_found', 'No such feedback entry.');
    const db = c.env.DB;
    await db.batch([
      db.prepare('DELETE FROM feedback WHERE id = ? AND dataset_id = ?').bind(entryId, datasetId),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'feedback.deleted', target: `dataset ${datasetId}`, outcome: 'ok', detail: { entry: entryId, author: row.user_id, quality: row.quality, feature: row.feature } }),
    ]);
    return c.body(null, 204);
  });
}
