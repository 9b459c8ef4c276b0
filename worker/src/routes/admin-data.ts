import type { Hono } from 'hono';
import {
  AdminDatasetAnswer,
  AdminDatasetsAnswer,
  AuditPageAnswer,
  EditDatasetBody,
  GrantBody,
  GrantsAnswer,
  RegisterDatasetBody,
  RevokedAnswer,
} from '../../../contracts/api/admin';
import { OkAnswer } from '../../../contracts/api/users';
import { LayoutError } from '../../../contracts/montage';
import { readManifest } from '../../../contracts/montage-schema';
import type { AppEnv } from '../app-env';
import { define, type RouteHandler } from '../auth/policy';
import { audit, auditPage, auditStatement } from '../db/audit';
import { csvDownload } from '../csv';
import {
  datasetById,
  datasetCost,
  datasetsFor,
  datasetSummary,
  manifestOf,
  deleteDatasetStatement,
  insertDatasetStatement,
  updateDatasetStatement,
  type DatasetRow,
} from '../db/datasets';
import { grantStatement, listGrants, revokeStatement } from '../db/grants';
import { userExists } from '../db/users';
import { deleteFolder } from '../r2-objects';
import { ApiError, invalidRequest } from '../errors';
import { idParam } from '../http/guards';

const ADMIN = { access: 'role', role: 'admin' } as const;

async function mustFind(db: D1Database, id: string): Promise<DatasetRow> {
  const row = await datasetById(db, id);
  if (!row) throw new ApiError(404, 'not_found', 'No such dataset.');
  return row;
}

/** A number from the query string, within [min, max], or the fallback when absent or not a number. */
function queryNumber(text: string | undefined, fallback: number, min: number, max: number): number {
  const n = Number(text ?? fallback) || fallback;
  return Math.min(max, Math.max(min, n));
}

/** POST /api/admin/datasets: a dataset for objects already in R2, its manifest read and checked first. */
const registerDataset: RouteHandler<typeof AdminDatasetAnswer, typeof RegisterDatasetBody> = async (c, { send, readBody }) => {
  const db = c.env.DB;
  const body = await readBody();
  // The pages are uploaded first (dataset:add); registering checks the manifest is really there.
  const object = await c.env.MONTAGES.get(`${body.objectPrefix}/manifest.json`);
  if (!object)
    throw invalidRequest({
      objectPrefix: 'No manifest.json under this prefix.',
    });
  const text = await object.text();
  let modality: string;
  try {
    modality = readManifest(JSON.parse(text)).modality;
  } catch (err) {
    if (!(err instanceof LayoutError || err instanceof SyntaxError)) throw err;
    throw invalidRequest({
      objectPrefix: 'The manifest there is not a Tessera montage manifest.',
    });
  }
  const id = crypto.randomUUID();
  const actorId = c.var.session.user.id;
  await db.batch([
    insertDatasetStatement(db, {
      id,
      title: body.title,
      description: body.description,
      modality: modality || 'OT',
      objectPrefix: body.objectPrefix,
      manifest: text,
      createdBy: actorId,
    }),
    auditStatement(db, { actorId, action: 'dataset.add', target: id, outcome: 'ok', detail: { title: body.title } }),
  ]);
  return send({ dataset: datasetSummary(await mustFind(db, id)) }, 201);
};

/** Admin: grants, datasets (register, edit, delete with feedback and objects) and the audit log. */
export function adminDataRoutes(app: Hono<AppEnv>): void {
  define(app, 'GET', '/api/admin/grants', { policy: ADMIN, answer: GrantsAnswer }, async (c, { send }) =>
    send({ grants: await listGrants(c.env.DB, { userId: c.req.query('userId') ?? null, datasetId: c.req.query('datasetId') ?? null }) }),
  );

  define(app, 'POST', '/api/admin/grants', { policy: ADMIN, body: GrantBody, answer: OkAnswer }, async (c, { send, readBody }) => {
    const db = c.env.DB;
    const body = await readBody();
    const [user, dataset] = await Promise.all([userExists(db, body.userId), datasetById(db, body.datasetId)]);
    if (!user || !dataset) throw new ApiError(404, 'not_found', 'No such user or dataset.');
    await db.batch([
      grantStatement(db, body.datasetId, body.userId, c.var.session.user.id),
      auditStatement(db, {
        actorId: c.var.session.user.id,
        action: 'grant.add',
        target: body.datasetId,
        outcome: 'ok',
        detail: { userId: body.userId },
      }),
    ]);
    return send({ ok: true }, 201);
  });

  define(app, 'DELETE', '/api/admin/grants', { policy: ADMIN, body: GrantBody, answer: RevokedAnswer }, async (c, { send, readBody }) => {
    const db = c.env.DB;
    const body = await readBody();
    const [result] = await db.batch([
      revokeStatement(db, body.datasetId, body.userId),
      auditStatement(db, {
        actorId: c.var.session.user.id,
        action: 'grant.revoke',
        target: body.datasetId,
        outcome: 'ok',
        detail: { userId: body.userId },
      }),
    ]);
    return send({ revoked: (result?.meta.changes ?? 0) > 0 });
  });

  define(app, 'GET', '/api/admin/datasets', { policy: ADMIN, answer: AdminDatasetsAnswer }, async (c, { send }) =>
    send({
      datasets: (await datasetsFor(c.env.DB, null)).map((row) => {
        const manifest = manifestOf(row);
        return { ...datasetSummary(row, manifest), ...datasetCost(manifest) };
      }),
    }),
  );

  define(app, 'POST', '/api/admin/datasets', { policy: ADMIN, body: RegisterDatasetBody, answer: AdminDatasetAnswer }, registerDataset);

  define(app, 'GET', '/api/admin/datasets/:id', { policy: ADMIN, answer: AdminDatasetAnswer }, async (c, { send }) =>
    send({ dataset: datasetSummary(await mustFind(c.env.DB, idParam(c))) }),
  );

  define(
    app,
    'PATCH',
    '/api/admin/datasets/:id',
    { policy: ADMIN, body: EditDatasetBody, answer: AdminDatasetAnswer },
    async (c, { send, readBody }) => {
      const db = c.env.DB;
      const row = await mustFind(db, idParam(c));
      const body = await readBody();
      await db.batch([
        updateDatasetStatement(db, row.id, { title: body.title ?? row.title, description: body.description ?? row.description }),
        auditStatement(db, { actorId: c.var.session.user.id, action: 'dataset.edit', target: row.id, outcome: 'ok' }),
      ]);
      return send({ dataset: datasetSummary(await mustFind(db, row.id)) });
    },
  );

  define(app, 'DELETE', '/api/admin/datasets/:id', { policy: ADMIN, answer: OkAnswer }, async (c, { send }) => {
    const db = c.env.DB;
    const row = await mustFind(db, idParam(c));
    // The objects first, in R2's chunks: a failure leaves the row (and the admin can delete again),
    // never images that no row points at.
    await deleteFolder(c.env.MONTAGES, row.object_prefix);
    await db.batch([
      deleteDatasetStatement(db, row.id),
      auditStatement(db, {
        actorId: c.var.session.user.id,
        action: 'dataset.remove',
        target: row.id,
        outcome: 'ok',
        detail: { title: row.title },
      }),
    ]);
    return send({ ok: true });
  });

  define(app, 'GET', '/api/admin/audit', { policy: ADMIN, answer: AuditPageAnswer }, async (c, { send }) =>
    send(
      await auditPage(c.env.DB, {
        ...auditFilter(c.req.query()),
        limit: queryNumber(c.req.query('limit'), 50, 1, 200),
        before: queryNumber(c.req.query('before'), Number.MAX_SAFE_INTEGER, 0, Number.MAX_SAFE_INTEGER),
      }),
    ),
  );

  define(app, 'GET', '/api/admin/audit.csv', { policy: ADMIN, answer: 'csv' }, async (c) => {
    const db = c.env.DB;
    const filter = auditFilter(c.req.query());
    const { entries } = await auditPage(db, { ...filter, limit: AUDIT_CSV_ROWS, before: Number.MAX_SAFE_INTEGER });
    await audit(db, { actorId: c.var.session.user.id, action: 'audit.export', outcome: 'ok', detail: { entries: entries.length, filter } });
    const table = entries.map((e) => [
      e.seq,
      new Date(e.at).toISOString(),
      e.actorId ?? '',
      e.action,
      e.target,
      e.outcome,
      JSON.stringify(e.detail),
    ]);
    return csvDownload('audit-log.csv', ['seq', 'time (UTC)', 'actor', 'action', 'target', 'outcome', 'detail'], table);
  });
}

/** The most rows one audit CSV holds (newest first); narrow the filter for older ones. */
export const AUDIT_CSV_ROWS = 10_000;

/** The audit filters of a query string: actor, action, outcome exactly; target as a part of it; a time range. */
function auditFilter(q: Record<string, string>) {
  const text = (name: string, max: number) => (q[name] ? q[name].slice(0, max) : null);
  return {
    since: queryNumber(q['since'], 0, 0, Number.MAX_SAFE_INTEGER),
    until: queryNumber(q['until'], Number.MAX_SAFE_INTEGER, 0, Number.MAX_SAFE_INTEGER),
    action: text('action', 64),
    actorId: text('actor', 128),
    outcome: text('outcome', 16),
    target: text('target', 200),
  };
}
