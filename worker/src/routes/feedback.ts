import type { Context, Hono } from 'hono';
import { ModerationBody } from '../../../contracts/api/admin';
import {
  FeedbackBody,
  FeedbackCreatedAnswer,
  FeedbackListQuery,
  FeedbackPageAnswer,
  FeedbackSummaryAnswer,
  IDEMPOTENCY_KEY,
  type FeedbackEntry,
} from '../../../contracts/api/feedback';
import type { AppEnv } from '../app-env';
import { spendWrite } from '../auth/budgets';
import { define, type RouteHandler } from '../auth/policy';
import { sha256Hex } from '../auth/encoding';
import { atLeast } from '../auth/roles';
import { csvDownload } from '../csv';
import { audit, auditStatement } from '../db/audit';
import {
  allFeedback,
  citableCount,
  deleteFeedbackStatement,
  feedbackAfter,
  newestFeedback,
  feedbackById,
  feedbackSummary,
  insertFeedback,
  sameSubmission,
  type FeedbackRow,
} from '../db/feedback';
import { ApiError, invalidRequest } from '../errors';
import { tellRoom } from '../room/notify';
import { idParam } from '../http/guards';

/** What a caller may see of an entry: viewers never get email or phone. */
function entryFor(row: FeedbackRow, contact: boolean, userId: string): FeedbackEntry {
  return {
    id: row.id,
    seq: row.seq,
    name: row.name,
    account: row.account,
    ...(contact ? { email: row.email, phone: row.phone } : {}),
    quality: row.quality,
    feature: row.feature,
    comments: row.comments,
    view: row.view_state,
    marks: JSON.parse(row.marks) as string[],
    createdAt: row.created_at,
    mine: row.user_id === userId,
  };
}

const seesContact = (c: Context<AppEnv>) => atLeast(c.var.session.user.role, 'clinician');

/** GET /api/datasets/:id/feedback.csv: every entry as formula-safe CSV, contact details only for those who may see them. */
const feedbackCsv: RouteHandler<'csv'> = async (c) => {
  const id = idParam(c);
  const contact = seesContact(c);
  const rows = await allFeedback(c.env.DB, id);
  // Contact details leaving in bulk are recorded: who, which dataset, how many entries.
  if (contact)
    await audit(c.env.DB, {
      actorId: c.var.session.user.id,
      action: 'feedback.export_contacts',
      target: `dataset ${id}`,
      outcome: 'ok',
      detail: { entries: rows.length },
    });
  const header = [
    'time (UTC)',
    'account',
    'name',
    ...(contact ? ['email', 'phone'] : []),
    'quality rank',
    'feature rank',
    'comments',
    'view',
    'marks cited',
  ];
  const origin = new URL(c.req.url).origin;
  const table = rows.map((r) => [
    new Date(r.created_at).toISOString(),
    r.account ?? '(deleted account)',
    r.name,
    ...(contact ? [r.email, r.phone] : []),
    r.quality,
    r.feature,
    r.comments,
    `${origin}/viewer/?id=${encodeURIComponent(id)}#${r.view_state}`,
    (JSON.parse(r.marks) as string[]).join(' '),
  ]);
  return csvDownload(`feedback-${id}.csv`, header, table);
};

/**
 * Per-dataset feedback: submit (clinicians and admins with a grant; idempotent by key), read after
 * a cursor (live updates by polling), CSV export, rank summary, and deletion by admins (audited).
 */
export function feedbackRoutes(app: Hono<AppEnv>): void {
  define(
    app,
    'POST',
    '/api/datasets/:id/feedback',
    { policy: { access: 'role', role: 'clinician', dataset: true }, body: FeedbackBody, answer: FeedbackCreatedAnswer },
    async (c, { send, readBody }) => {
      const key = c.req.header('Idempotency-Key') ?? '';
      if (!IDEMPOTENCY_KEY.test(key))
        throw new ApiError(400, 'idempotency_key_required', 'Send an Idempotency-Key header of 8 to 128 letters, digits, - or _.');
      const body = await readBody();
      const { user } = c.var.session;
      const cited = [...new Set(body.marks)];
      if ((await citableCount(c.env.DB, idParam(c), cited)) !== cited.length)
        throw invalidRequest({
          marks: 'A cited mark is not on this study (it may have been deleted).',
        });
      body.marks = cited;
      // Keys are the client's own: scoped to (dataset, user, key), so another user who sends the same
      // key makes an entry of their own and learns nothing about the first. Stored as a digest, which
      // keeps the column's (dataset, key) uniqueness.
      const scoped = await sha256Hex(`${user.id}:${key}`);
      await spendWrite(c, 'feedback');
      const { row, created } = await insertFeedback(c.env.DB, idParam(c), user.id, scoped, body);
      if (!created && !sameSubmission(row, user.id, body)) {
        throw new ApiError(
          409,
          'idempotency_conflict',
          'This submission key was already used for a different entry. Reload the page and submit again.',
        );
      }
      if (created) {
        await audit(c.env.DB, {
          actorId: user.id,
          action: 'feedback.submit',
          target: `dataset ${idParam(c)}`,
          outcome: 'ok',
          detail: { entry: row.id },
        });
        tellRoom(c, idParam(c), 'feedback');
      }
      return send({ entry: entryFor(row, true, user.id), replayed: !created }, created ? 201 : 200);
    },
  );

  define(
    app,
    'GET',
    '/api/datasets/:id/feedback',
    {
      policy: { access: 'role', role: 'viewer', dataset: true },
      query: { schema: FeedbackListQuery, refusal: 'after must be a cursor (a whole number), limit and newest 1 to 500.' },
      answer: FeedbackPageAnswer,
    },
    async (c, { send, readQuery }) => {
      const query = readQuery();
      const contact = seesContact(c);
      if (query.newest !== undefined) {
        const newest = await newestFeedback(c.env.DB, idParam(c), query.newest);
        return send({
          entries: newest.rows.map((r) => entryFor(r, contact, c.var.session.user.id)),
          cursor: 0,
          total: newest.total,
          more: newest.total > newest.rows.length,
        });
      }
      const { rows, total } = await feedbackAfter(c.env.DB, idParam(c), query.after, query.limit);
      const cursor = rows.length ? rows[rows.length - 1]!.seq : query.after;
      return send({
        entries: rows.map((r) => entryFor(r, contact, c.var.session.user.id)),
        cursor,
        total,
        more: rows.length === query.limit,
      });
    },
  );

  define(
    app,
    'GET',
    '/api/datasets/:id/feedback.csv',
    { policy: { access: 'role', role: 'viewer', dataset: true }, answer: 'csv' },
    feedbackCsv,
  );

  define(
    app,
    'GET',
    '/api/datasets/:id/feedback/summary',
    { policy: { access: 'role', role: 'viewer', dataset: true }, answer: FeedbackSummaryAnswer },
    async (c, { send }) => send(await feedbackSummary(c.env.DB, idParam(c))),
  );

  define(
    app,
    'DELETE',
    '/api/datasets/:id/feedback/:entry',
    { policy: { access: 'role', role: 'admin', dataset: true }, body: ModerationBody, answer: 'empty' },
    async (c, { readBody }) => {
      const datasetId = idParam(c);
      const entryId = idParam(c, 'entry');
      // Moderation says why: the reason is kept in the audit row with what was removed.
      const { reason } = await readBody();
      const row = await feedbackById(c.env.DB, datasetId, entryId);
      if (!row) throw new ApiError(404, 'not_found', 'No such feedback entry.');
      const db = c.env.DB;
      await db.batch([
        deleteFeedbackStatement(db, datasetId, entryId),
        auditStatement(db, {
          actorId: c.var.session.user.id,
          action: 'feedback.deleted',
          target: `dataset ${datasetId}`,
          outcome: 'ok',
          detail: { entry: entryId, author: row.user_id, quality: row.quality, feature: row.feature, reason },
        }),
      ]);
      tellRoom(c, datasetId, 'feedback');
      return c.body(null, 204);
    },
  );
}
