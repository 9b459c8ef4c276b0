import type { Hono } from 'hono';
import { z } from 'zod';
import type { AppEnv } from '../app-env';
import { auditStatement } from '../audit';
import { define } from '../auth/policy';
import { datasetById, datasetsFor, datasetSummary } from '../db/datasets';
import { ApiError } from '../errors';
import { idParam, readJson } from '../http/guards';

const ADMIN = { access: 'role', role: 'admin' } as const;
const Grant = z.object({ userId: z.string().regex(/^[A-Za-z0-9-]{1,64}$/), datasetId: z.string().regex(/^[A-Za-z0-9-]{1,64}$/) });
const RegisterDataset = z.object({
  title: z.string().trim().min(1).max(200),
  description: z.string().max(10000).default(''),
  objectPrefix: z.string().regex(/^datasets\/[0-9a-f]{16,64}$/, 'datasets/<hex> as dataset:add makes it'),
});
const EditDataset = z.object({ title: z.string().trim().min(1).max(200).optional(), description: z.string().max(10000).optional() });

/** Admin: grants, datasets (register, edit, delete with feedback and objects) and the audit log. */
export function adminDataRoutes(app: Hono<AppEnv>): void {
  define(app, 'GET', '/api/admin/grants', ADMIN, async (c) => {
    const userId = c.req.query('userId');
    const datasetId = c.req.query('datasetId');
    const { results } = await c.env.DB.prepare(
      `SELECT g.dataset_id AS datasetId, g.user_id AS userId, u.username, d.title, g.granted_at AS grantedAt
       FROM dataset_grants g JOIN users u ON u.id = g.user_id JOIN datasets d ON d.id = g.dataset_id
       WHERE (?1 IS NULL OR g.user_id = ?1) AND (?2 IS NULL OR g.dataset_id = ?2) ORDER BY d.title, u.username`,
    )
      .bind(userId ?? null, datasetId ?? null)
      .all();
    return c.json({ grants: results });
  });

  define(app, 'POST', '/api/admin/grants', ADMIN, async (c) => {
    const db = c.env.DB;
    const body = await readJson(c, Grant);
    const [user, dataset] = await Promise.all([db.prepare('SELECT 1 FROM users WHERE id = ?').bind(body.userId).first(), datasetById(db, body.datasetId)]);
    if (!user || !dataset) throw new ApiError(404, 'not_found', 'No such user or dataset.');
    await db.batch([
      db.prepare('INSERT INTO dataset_grants (dataset_id, user_id, granted_by, granted_at) VALUES (?, ?, ?, ?) ON CONFLICT DO NOTHING').bind(body.datasetId, body.userId, c.var.session.user.id, Date.now()),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'grant.add', target: body.datasetId, outcome: 'ok', detail: { userId: body.userId } }),
    ]);
    return c.json({ ok: true }, 201);
  });

  define(app, 'DELETE', '/api/admin/grants', ADMIN, async (c) => {
    const db = c.env.DB;
    const body = await readJson(c, Grant);
    const [result] = await db.batch([
      db.prepare('DELETE FROM dataset_grants WHERE dataset_id = ? AND user_id = ?').bind(body.datasetId, body.userId),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'grant.revoke', target: body.datasetId, outcome: 'ok', detail: { userId: body.userId } }),
    ]);
    return c.json({ revoked: (result?.meta.changes ?? 0) > 0 });
  });

  define(app, 'GET', '/api/admin/datasets', ADMIN, async (c) => c.json({ datasets: (await datasetsFor(c.env.DB, null)).map(datasetSummary) }));

  define(app, 'POST', '/api/admin/datasets', ADMIN, async (c) => {
    const db = c.env.DB;
    const body = await readJson(c, RegisterDataset);
    // The pages are uploaded first (dataset:add); registering checks the manifest is really there.
    const object = await c.env.MONTAGES.get(`${body.objectPrefix}/manifest.json`);
    if (!object) throw new ApiError(400, 'invalid_request', 'Some fields are missing or invalid.', { objectPrefix: 'No manifest.json under this prefix.' });
    const text = await object.text();
    let manifest: { format?: string; modality?: string; pages?: unknown[] };
    try {
      manifest = JSON.parse(text);
    } catch {
      manifest = {};
    }
    if (manifest.format !== 'tessera-montage' || !Array.isArray(manifest.pages)) {
      throw new ApiError(400, 'invalid_request', 'Some fields are missing or invalid.', { objectPrefix: 'The manifest there is not a Tessera montage manifest.' });
    }
    const id = crypto.randomUUID();
    const now = Date.now();
    await db.batch([
      db.prepare('INSERT INTO datasets (id, title, description, modality, object_prefix, manifest, created_by, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)').bind(id, body.title, body.description, String(manifest.modality ?? 'OT').slice(0, 16), body.objectPrefix, text, c.var.session.user.id, now, now),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'dataset.add', target: id, outcome: 'ok', detail: { title: body.title } }),
    ]);
    return c.json({ dataset: datasetSummary((await datasetById(db, id))!) }, 201);
  });

  define(app, 'GET', '/api/admin/datasets/:id', ADMIN, async (c) => {
    const row = await datasetById(c.env.DB, idParam(c));
    if (!row) throw new ApiError(404, 'not_found', 'No such dataset.');
    return c.json({ dataset: datasetSummary(row) });
  });

  define(app, 'PATCH', '/api/admin/datasets/:id', ADMIN, async (c) => {
    const db = c.env.DB;
    const row = await datasetById(db, idParam(c));
    if (!row) throw new ApiError(404, 'not_found', 'No such dataset.');
    const body = await readJson(c, EditDataset);
    await db.batch([
      db.prepare('UPDATE datasets SET title = ?, description = ?, updated_at = ? WHERE id = ?').bind(body.title ?? row.title, body.description ?? row.description, Date.now(), row.id),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'dataset.edit', target: row.id, outcome: 'ok' }),
    ]);
    return c.json({ dataset: datasetSummary((await datasetById(db, row.id))!) });
  });

  define(app, 'DELETE', '/api/admin/datasets/:id', ADMIN, async (c) => {
    const db = c.env.DB;
    const row = await datasetById(db, idParam(c));
    if (!row) throw new ApiError(404, 'not_found', 'No such dataset.');
    const manifest = JSON.parse(row.manifest) as { pages: Array<{ file: string }>; thumbnail?: { file: string } };
    await db.batch([
      db.prepare('DELETE FROM datasets WHERE id = ?').bind(row.id),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'dataset.remove', target: row.id, outcome: 'ok', detail: { title: row.title } }),
    ]);
    await c.env.MONTAGES.delete([...manifest.pages.map((p) => `${row.object_prefix}/${p.file}`), ...(manifest.thumbnail ? [`${row.object_prefix}/${manifest.thumbnail.file}`] : []), `${row.object_prefix}/manifest.json`]);
    return c.json({ ok: true });
  });

  define(app, 'GET', '/api/admin/audit', ADMIN, async (c) => {
    const limit = Math.min(200, Math.max(1, Number(c.req.query('limit') ?? 50) || 50));
    const before = Number(c.req.query('before') ?? Number.MAX_SAFE_INTEGER) || Number.MAX_SAFE_INTEGER;
    const since = Number(c.req.query('since') ?? 0) || 0;
    const { results } = await c.env.DB.prepare(
      `SELECT seq, at, actor_id AS actorId, action, target, outcome, detail FROM audit_log
       WHERE seq < ?1 AND at >= ?2 AND (?3 IS NULL OR action = ?3) AND (?4 IS NULL OR actor_id = ?4) AND (?5 IS NULL OR outcome = ?5)
       ORDER BY seq DESC LIMIT ?6`,
    )
      .bind(before, since, c.req.query('action') ?? null, c.req.query('actor') ?? null, c.req.query('outcome') ?? null, limit + 1)
      .all<{ seq: number; detail: string }>();
    const page = results.slice(0, limit).map((r) => ({ ...r, detail: JSON.parse(r.detail) }));
    return c.json({ entries: page, next: results.length > limit ? page.at(-1)!.seq : null });
  });
}
