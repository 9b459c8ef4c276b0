import type { Hono } from 'hono';
import { SegmentationNamesAnswer, VerdictAnswer, VerdictBody, VerdictsAnswer, VERDICT_NAMES } from '../../../contracts/api/verdicts';
import type { AppEnv } from '../app-env';
import { spendWrite } from '../auth/budgets';
import { define } from '../auth/policy';
import { csvDownload } from '../csv';
import { auditStatement } from '../db/audit';
import { markById } from '../db/marks';
import { segmentationById, segmentationManifestOf, segmentationsOf } from '../db/segmentations';
import { deleteVerdictStatement, upsertVerdictStatement, verdictFor, verdictOf, verdictsOf } from '../db/verdicts';
import { ApiError, invalidRequest } from '../errors';
import { idParam } from '../http/guards';
import { tellRoom } from '../room/notify';

const READ = { access: 'role', role: 'viewer', dataset: true } as const;
const WRITE = { access: 'role', role: 'clinician', dataset: true } as const;
const PATH = '/api/datasets/:id/segmentations/:segmentation/segments/:value/verdict';

/** The segmentation and segment a verdict path names, or 404. */
async function segmentOf(db: D1Database, datasetId: string, segmentationId: string, valueText: string) {
  const row = /^[0-9a-f]{24}$/.test(segmentationId) ? await segmentationById(db, datasetId, segmentationId) : null;
  if (!row) throw new ApiError(404, 'not_found', 'No such segmentation.');
  const value = /^-?\d{1,10}$/.test(valueText) ? Number(valueText) : Number.NaN;
  const segment = segmentationManifestOf(row).segments.find((s) => s.value === value);
  if (!segment) throw new ApiError(404, 'not_found', 'No such segment.');
  return { row, segment };
}

/**
 * Verdicts on segments: everyone granted reads them; clinicians and admins with a grant give one
 * per segment (a new one replaces it) and withdraw their own. Each change is written with its
 * audit row (what it was, what it is) in one batch, then the room is told.
 */
export function verdictRoutes(app: Hono<AppEnv>): void {
  define(app, 'GET', '/api/datasets/:id/verdicts', { policy: READ, answer: VerdictsAnswer }, async (c, { send }) => {
    const me = c.var.session.user.id;
    return send({ verdicts: (await verdictsOf(c.env.DB, idParam(c))).map((r) => verdictFor(r, me)) });
  });

  // The segment names alone, for the sheet: no signed page URLs issued, so nothing to audit.
  define(app, 'GET', '/api/datasets/:id/segmentations', { policy: READ, answer: SegmentationNamesAnswer }, async (c, { send }) => {
    const rows = await segmentationsOf(c.env.DB, idParam(c));
    return send({
      segmentations: rows.map((r) => ({
        id: r.id,
        title: r.title,
        segments: segmentationManifestOf(r).segments.map(({ value, name }) => ({ value, name })),
      })),
    });
  });

  define(app, 'PUT', PATH, { policy: WRITE, body: VerdictBody, answer: VerdictAnswer }, async (c, { send, readBody }) => {
    const db = c.env.DB;
    const datasetId = idParam(c);
    const user = c.var.session.user;
    const { row, segment } = await segmentOf(db, datasetId, c.req.param('segmentation') ?? '', c.req.param('value') ?? '');
    const body = await readBody();
    if (body.mark && !(await markById(db, datasetId, body.mark))) throw invalidRequest({ mark: 'No such mark on this study.' });
    await spendWrite(c, 'verdicts');
    const before = await verdictOf(db, row.id, segment.value, user.id);
    await db.batch([
      upsertVerdictStatement(db, {
        id: crypto.randomUUID(),
        datasetId,
        segmentationId: row.id,
        value: segment.value,
        userId: user.id,
        verdict: body.verdict,
        comment: body.comment,
        mark: body.mark,
      }),
      auditStatement(db, {
        actorId: user.id,
        action: 'verdict.set',
        target: `dataset ${datasetId}`,
        outcome: 'ok',
        detail: {
          segmentation: row.id,
          segment: segment.value,
          verdict: body.verdict,
          previous: before?.verdict ?? null,
          comment: body.comment,
        },
      }),
    ]);
    tellRoom(c, datasetId, 'verdicts');
    return send({ verdict: verdictFor((await verdictOf(db, row.id, segment.value, user.id))!, user.id) });
  });

  define(app, 'DELETE', PATH, { policy: WRITE, answer: 'empty' }, async (c) => {
    const db = c.env.DB;
    const datasetId = idParam(c);
    const user = c.var.session.user;
    const { row, segment } = await segmentOf(db, datasetId, c.req.param('segmentation') ?? '', c.req.param('value') ?? '');
    const before = await verdictOf(db, row.id, segment.value, user.id);
    if (!before) throw new ApiError(404, 'not_found', 'You have given no verdict on this segment.');
    await spendWrite(c, 'verdicts');
    await db.batch([
      deleteVerdictStatement(db, row.id, segment.value, user.id),
      auditStatement(db, {
        actorId: user.id,
        action: 'verdict.withdraw',
        target: `dataset ${datasetId}`,
        outcome: 'ok',
        detail: { segmentation: row.id, segment: segment.value, previous: before.verdict },
      }),
    ]);
    tellRoom(c, datasetId, 'verdicts');
    return c.body(null, 204);
  });

  define(app, 'GET', '/api/datasets/:id/verdicts.csv', { policy: READ, answer: 'csv' }, async (c) => {
    const db = c.env.DB;
    const id = idParam(c);
    const segmentations = new Map(
      (await segmentationsOf(db, id)).map((s) => [s.id, { title: s.title, manifest: segmentationManifestOf(s) }]),
    );
    const header = ['segmentation', 'segment value', 'segment', 'reviewer', 'verdict', 'comment', 'mark', 'updated (UTC)'];
    const table = (await verdictsOf(db, id)).map((r) => {
      const s = segmentations.get(r.segmentation_id);
      return [
        s?.title ?? r.segmentation_id,
        r.segment_value,
        s?.manifest.segments.find((x) => x.value === r.segment_value)?.name ?? '',
        r.author ?? '(deleted account)',
        VERDICT_NAMES[r.verdict],
        r.comment,
        r.mark_id ?? '',
        new Date(r.updated_at).toISOString(),
      ];
    });
    return csvDownload(`verdicts-${id}.csv`, header, table);
  });
}
