import type { Hono } from 'hono';
import {
  MarkAnswer,
  MarkBody,
  MarksAnswer,
  MarksQuery,
  MAX_MARKS_PER_USER,
  MARK_POINTS,
  UpdateMarkBody,
  type NewMark,
} from '../../../contracts/api/marks';
import { patientBounds, type Vec3 } from '../../../contracts/montage';
import type { AppEnv } from '../app-env';
import { refuseWrite, spendWrite, writeClaimStatement } from '../auth/budgets';
import { define } from '../auth/policy';
import { csvDownload } from '../csv';
import { auditIfChangedStatement, auditStatement } from '../db/audit';
import { datasetById, manifestOf } from '../db/datasets';
import {
  createdEventStatement,
  deleteMarkStatement,
  eventStatement,
  insertMarkStatement,
  allMarks,
  markById,
  markCount,
  markExists,
  markFor,
  marksChangedAfter,
  marksOf,
  markStatement,
  updateMarkStatement,
  type EventPlace,
  type MarkRow,
} from '../db/marks';
import { ApiError, invalidRequest } from '../errors';
import { pushMarks } from '../room/notify';
import { idParam } from '../http/guards';

const READ = { access: 'role', role: 'viewer', dataset: true } as const;
const WRITE = { access: 'role', role: 'clinician', dataset: true } as const;

/** How far outside the volume a mark may lie (a ruler end just past the skin, a label beside it). */
export const MARK_MARGIN_MM = 20;

/**
 * Datasets' patient-space boxes, kept by this isolate so a mark's write does not read and parse the
 * manifest each time: a dataset's manifest never changes once it is added (only its title and
 * description do), and the route's policy has found the dataset before the box is asked for. At
 * most BOUNDS_KEPT, the oldest let go first.
 */
const boundsKept = new Map<string, { min: Vec3; max: Vec3 }>();
const BOUNDS_KEPT = 256;

async function boundsOf(db: D1Database, datasetId: string): Promise<{ min: Vec3; max: Vec3 }> {
  const kept = boundsKept.get(datasetId);
  if (kept) return kept;
  const row = await datasetById(db, datasetId);
  if (!row) throw new ApiError(404, 'not_found', 'No such dataset.');
  const bounds = patientBounds(manifestOf(row));
  if (boundsKept.size >= BOUNDS_KEPT) boundsKept.delete(boundsKept.keys().next().value!);
  boundsKept.set(datasetId, bounds);
  return bounds;
}

/** Every point inside the dataset's patient-space box plus the margin, or a field error. */
async function checkInside(db: D1Database, datasetId: string, points: readonly Vec3[]): Promise<void> {
  const { min, max } = await boundsOf(db, datasetId);
  const outside = points.findIndex((p) => p.some((v, k) => v < min[k]! - MARK_MARGIN_MM || v > max[k]! + MARK_MARGIN_MM));
  if (outside >= 0)
    throw invalidRequest({ [`points.${outside}`]: `This point lies outside the study (more than ${MARK_MARGIN_MM} mm beyond its edge).` });
}

async function mustFind(db: D1Database, datasetId: string, id: string): Promise<MarkRow> {
  const row = await markById(db, datasetId, id);
  if (!row) throw new ApiError(404, 'not_found', 'No such mark.');
  return row;
}

/**
 * Marks on a dataset: everyone granted reads them; clinicians and admins with a grant make them
 * and change or delete their own; admins delete anyone's. Each change is written with its audit
 * row and its event (the cursor live readers follow) in one batch, before anyone is told.
 */
export function markRoutes(app: Hono<AppEnv>): void {
  const query = { schema: MarksQuery, refusal: 'after must be a cursor (a whole number).' };
  define(app, 'GET', '/api/datasets/:id/marks', { policy: READ, query, answer: MarksAnswer }, async (c, { send, readQuery }) => {
    const { after } = readQuery();
    const id = idParam(c);
    const me = c.var.session.user.id;
    if (after === undefined) {
      const { rows, cursor } = await allMarks(c.env.DB, id);
      return send({ marks: rows.map((r) => markFor(r, me)), deleted: [], cursor });
    }
    const { rows, deleted, cursor } = await marksChangedAfter(c.env.DB, id, after);
    return send({ marks: rows.map((r) => markFor(r, me)), deleted, cursor });
  });

  define(app, 'POST', '/api/datasets/:id/marks', { policy: WRITE, body: MarkBody, answer: MarkAnswer }, async (c, { send, readBody }) => {
    const db = c.env.DB;
    const datasetId = idParam(c);
    const user = c.var.session.user;
    const body: NewMark = await readBody();
    await checkInside(db, datasetId, body.points);
    const at = Date.now();
    const [claimed, inserted, event, stored] = await db.batch<unknown>([
      writeClaimStatement(c, 'marks', at),
      insertMarkStatement(db, datasetId, user.id, body, at),
      createdEventStatement(db, datasetId, body.id),
      markStatement(db, datasetId, body.id),
      auditIfChangedStatement(db, {
        actorId: user.id,
        action: 'mark.create',
        target: `dataset ${datasetId}`,
        outcome: 'ok',
        detail: { mark: body.id, kind: body.kind },
      }),
    ]);
    if (claimed!.results.length === 0) await refuseWrite(c, 'marks', at);
    const row = (stored?.results[0] as MarkRow | undefined) ?? null;
    const place = event?.results[0] as EventPlace | undefined;
    if ((inserted?.meta.changes ?? 0) === 1 && row && place) {
      pushMarks(c, datasetId, place, { rows: [row], deleted: [] });
      return send({ mark: markFor(row, user.id) }, 201);
    }
    // Not inserted: the same mark sent again (answered as it is), an id taken, or the cap reached.
    if (row && row.user_id === user.id && row.kind === body.kind) return send({ mark: markFor(row, user.id) }, 200);
    if (row || (await markExists(db, body.id))) throw new ApiError(409, 'mark_id_taken', 'This mark id is taken; make the mark again.');
    if ((await markCount(db, datasetId, user.id)) >= MAX_MARKS_PER_USER)
      throw new ApiError(409, 'too_many_marks', `You keep ${MAX_MARKS_PER_USER} marks on this study already; delete some first.`);
    throw new ApiError(409, 'not_saved', 'The mark was not saved; try again.');
  });

  define(
    app,
    'PATCH',
    '/api/datasets/:id/marks/:mark',
    { policy: WRITE, body: UpdateMarkBody, answer: MarkAnswer },
    async (c, { send, readBody }) => {
      const db = c.env.DB;
      const datasetId = idParam(c);
      const user = c.var.session.user;
      const row = await mustFind(db, datasetId, idParam(c, 'mark'));
      if (row.user_id !== user.id) throw new ApiError(403, 'not_yours', 'Only its author changes a mark.');
      const body = await readBody();
      if (body.points) {
        const { min, max } = MARK_POINTS[row.kind];
        if (body.points.length < min || body.points.length > max)
          throw invalidRequest({ points: `A ${row.kind} has ${min === max ? min : `${min} to ${max}`} points.` });
        await checkInside(db, datasetId, body.points);
      }
      const next: MarkRow = {
        ...row,
        points: body.points ? JSON.stringify(body.points) : row.points,
        label: body.label ?? row.label,
        note: body.note ?? row.note,
        colour: body.colour ?? row.colour,
      };
      await spendWrite(c, 'marks');
      const [, event, changed] = await db.batch<unknown>([
        updateMarkStatement(db, next),
        eventStatement(db, datasetId, 'mark.updated', row.id),
        markStatement(db, datasetId, row.id),
        auditStatement(db, {
          actorId: user.id,
          action: 'mark.update',
          target: `dataset ${datasetId}`,
          outcome: 'ok',
          detail: { mark: row.id, fields: Object.keys(body) },
        }),
      ]);
      const now = changed!.results[0] as MarkRow;
      pushMarks(c, datasetId, event!.results[0] as EventPlace, { rows: [now], deleted: [] });
      return send({ mark: markFor(now, user.id) });
    },
  );

  define(app, 'DELETE', '/api/datasets/:id/marks/:mark', { policy: WRITE, answer: 'empty' }, async (c) => {
    const db = c.env.DB;
    const datasetId = idParam(c);
    const user = c.var.session.user;
    const row = await mustFind(db, datasetId, idParam(c, 'mark'));
    if (row.user_id !== user.id && user.role !== 'admin')
      throw new ApiError(403, 'not_yours', 'Only its author or an admin deletes a mark.');
    await spendWrite(c, 'marks');
    const [, event] = await db.batch<unknown>([
      deleteMarkStatement(db, datasetId, row.id),
      eventStatement(db, datasetId, 'mark.deleted', row.id),
      auditStatement(db, {
        actorId: user.id,
        action: 'mark.delete',
        target: `dataset ${datasetId}`,
        outcome: 'ok',
        detail: { mark: row.id, kind: row.kind, author: row.user_id },
      }),
    ]);
    pushMarks(c, datasetId, event!.results[0] as EventPlace, { rows: [], deleted: [row.id] });
    return c.body(null, 204);
  });

  define(app, 'GET', '/api/datasets/:id/marks.csv', { policy: READ, answer: 'csv' }, async (c) => {
    const id = idParam(c);
    const rows = await marksOf(c.env.DB, id);
    const header = ['id', 'kind', 'plane', 'label', 'note', 'colour', 'author', 'created (UTC)', 'points (RAS mm)'];
    const table = rows.map((r) => [
      r.id,
      r.kind,
      r.plane ?? '',
      r.label,
      r.note,
      r.colour,
      r.author ?? '(deleted account)',
      new Date(r.created_at).toISOString(),
      (JSON.parse(r.points) as Vec3[]).map((p) => p.map((v) => v.toFixed(2)).join(' ')).join('; '),
    ]);
    return csvDownload(`marks-${id}.csv`, header, table);
  });
}
