import type { Context, Hono } from 'hono';
import { AdminDatasetAnswer } from '../../../contracts/api/admin';
import {
  ObjectVerifiedAnswer,
  StartedUploadAnswer,
  StartUploadBody,
  UPLOAD_TICKET_HEADER,
  UPLOAD_TTL_MS,
  UploadAnswer,
  MAX_UPLOAD_OBJECT_BYTES,
  type Upload,
} from '../../../contracts/api/uploads';
import { OkAnswer } from '../../../contracts/api/users';
import { LayoutError, montageFiles, type MontageManifest } from '../../../contracts/montage';
import { segmentationPrefix, type SegmentationManifest } from '../../../contracts/segmentation';
import { readSegmentationManifest } from '../../../contracts/segmentation-schema';
import { readManifest, sameShape } from '../../../contracts/montage-schema';
import type { AppEnv } from '../app-env';
import { randomBytes, sha256Hex, toBase64Url, toHex } from '../auth/encoding';
import { define, type RouteHandler } from '../auth/policy';
import { auditIfChangedStatement, auditStatement } from '../db/audit';
import { datasetById, datasetSummary } from '../db/datasets';
import {
  completeUploadStatement,
  datasetFromUploadStatement,
  deleteUploadStatement,
  liveUploadOf,
  markVerified,
  newUploadStatements,
  resumeUploadStatement,
  segmentationsFromUploadStatement,
  uploadById,
  uploadObjects,
  uploadSegmentations,
  type UploadRow,
  type UploadSegmentation,
} from '../db/uploads';
import { deleteFolder } from '../r2-objects';
import { ApiError, invalidRequest } from '../errors';
import { idParam } from '../http/guards';

const ADMIN = { access: 'role', role: 'admin' } as const;
const notFound = () => new ApiError(404, 'not_found', 'No such upload.');

/**
 * The objects an upload takes: every file the manifest names but manifest.json (the Worker writes
 * that itself), and each segmentation's label pages as `labels/<id>/page-NNN.png`.
 */
function expectedObjects(
  manifest: MontageManifest,
  segmentations: UploadSegmentation[],
): Array<{ name: string; bytes: number; sha256: string }> {
  const pages = [...manifest.pages, ...(manifest.coarse?.pages ?? [])].map((p) => ({ name: p.file, bytes: p.bytes, sha256: p.sha256 }));
  const labels = segmentations.flatMap((s) =>
    s.manifest.pages.map((p) => ({ name: `labels/${s.id}/${p.file}`, bytes: p.bytes, sha256: p.sha256 })),
  );
  const thumbnail = manifest.thumbnail
    ? [{ name: manifest.thumbnail.file, bytes: manifest.thumbnail.bytes, sha256: manifest.thumbnail.sha256 }]
    : [];
  return [...pages, ...thumbnail, ...labels];
}

/** The segmentations sent with a study, each checked against the montage's grid and given its id; titles distinct. */
function checkedSegmentations(given: Array<{ title: string; manifest: unknown }>, montage: MontageManifest): UploadSegmentation[] {
  const titles = new Set<string>();
  return given.map((s, k) => {
    const field = `segmentations.${k}`;
    let manifest: SegmentationManifest;
    try {
      manifest = readSegmentationManifest(s.manifest, montage.dims);
    } catch (err) {
      if (!(err instanceof LayoutError)) throw err;
      throw invalidRequest({ [`${field}.manifest`]: `Not a Tessera segmentation of this study: ${err.message}.` });
    }
    if (!sameShape(s.manifest, manifest))
      throw invalidRequest({ [`${field}.manifest`]: 'The segmentation holds fields a Tessera segmentation does not have.' });
    if (titles.has(s.title)) throw invalidRequest({ [`${field}.title`]: 'Two segmentations of the study share this title.' });
    titles.add(s.title);
    return { id: toHex(randomBytes(12)), title: s.title, manifest };
  });
}

async function describe(db: D1Database, row: UploadRow): Promise<Upload> {
  const objects = await uploadObjects(db, row.id);
  return {
    id: row.id,
    expiresAt: row.expires_at,
    datasetId: row.dataset_id,
    segmentations: uploadSegmentations(row).map(({ id, title }) => ({ id, title })),
    objects: objects.map((o) => ({
      name: o.name,
      bytes: o.bytes,
      sha256: o.sha256,
      contentType: 'image/png',
      verified: o.verified_at !== null,
    })),
  };
}

/** The caller's own upload (another admin's answers as an unknown one does). */
async function ownUpload(c: Context<AppEnv>): Promise<UploadRow> {
  const row = await uploadById(c.env.DB, idParam(c));
  if (!row || row.created_by !== c.var.session.user.id) throw notFound();
  return row;
}

/** The caller's live upload, with its ticket: a wrong, old or missing ticket, or an expired upload, is refused. */
async function ticketed(c: Context<AppEnv>): Promise<UploadRow> {
  const row = await ownUpload(c);
  const ticket = c.req.header(UPLOAD_TICKET_HEADER) ?? '';
  if (!/^[A-Za-z0-9_-]{43}$/.test(ticket) || (await sha256Hex(ticket)) !== row.ticket_hash)
    throw new ApiError(403, 'bad_ticket', 'This upload ticket is not valid; start the upload again.');
  if (row.expires_at <= Date.now()) throw new ApiError(410, 'upload_expired', 'This upload has expired; start it again.');
  return row;
}

/** POST /api/admin/uploads: an upload for a checked manifest, or the same admin's unfinished one for the same study resumed with a fresh ticket. */
const startUpload: RouteHandler<typeof StartedUploadAnswer, typeof StartUploadBody> = async (c, { send, readBody }) => {
  const db = c.env.DB;
  const body = await readBody();
  let manifest: MontageManifest;
  try {
    manifest = readManifest(body.manifest);
  } catch (err) {
    if (!(err instanceof LayoutError)) throw err;
    throw invalidRequest({
      manifest: `Not a Tessera montage manifest: ${err.message}.`,
    });
  }
  if (!sameShape(body.manifest, manifest))
    throw invalidRequest({
      manifest: 'The manifest holds fields a Tessera montage does not have.',
    });
  const segmentations = checkedSegmentations(body.segmentations, manifest);
  const objects = expectedObjects(manifest, segmentations);
  if (objects.some((o) => o.bytes > MAX_UPLOAD_OBJECT_BYTES))
    throw invalidRequest({
      manifest: `A page is larger than ${MAX_UPLOAD_OBJECT_BYTES} bytes.`,
    });
  const text = JSON.stringify(manifest);
  // The same study with the same segmentations resumes; with others it is another upload.
  const manifestHash = await sha256Hex(
    segmentations.length ? JSON.stringify([text, segmentations.map((s) => [s.title, s.manifest])]) : text,
  );
  const actorId = c.var.session.user.id;
  const ticket = toBase64Url(randomBytes(32));
  const now = Date.now();
  const expiresAt = now + UPLOAD_TTL_MS;
  // The same admin sending the same study again (after a reload, a lost connection) resumes it.
  const live = await liveUploadOf(db, actorId, manifestHash, now);
  if (live) {
    await resumeUploadStatement(db, live.id, {
      ticketHash: await sha256Hex(ticket),
      expiresAt,
      title: body.title,
      description: body.description,
    }).run();
    return send({ upload: await describe(db, { ...live, expires_at: expiresAt }), ticket, resumed: true });
  }
  const id = crypto.randomUUID();
  const row = {
    id,
    ticket_hash: await sha256Hex(ticket),
    created_by: actorId,
    title: body.title,
    description: body.description,
    object_prefix: `datasets/${toHex(randomBytes(12))}`,
    manifest: text,
    manifest_hash: manifestHash,
    created_at: now,
    expires_at: expiresAt,
    segmentations: JSON.stringify(segmentations),
  };
  await db.batch([
    ...newUploadStatements(db, row, objects),
    auditStatement(db, {
      actorId,
      action: 'upload.start',
      target: id,
      outcome: 'ok',
      detail: { title: body.title, objects: objects.length, segmentations: segmentations.length },
    }),
  ]);
  return send({ upload: await describe(db, { ...row, dataset_id: null }), ticket, resumed: false }, 201);
};

/** PUT an object of an upload: a montage file (`objects/:name`) or a label page (`objects/labels/:segmentation/:name`). */
const putObject: RouteHandler<typeof ObjectVerifiedAnswer> = async (c, { send }) => {
  const db = c.env.DB;
  const upload = await ticketed(c);
  const segmentation = c.req.param('segmentation');
  const name = `${segmentation ? `labels/${segmentation}/` : ''}${c.req.param('name') ?? ''}`;
  const objects = await uploadObjects(db, upload.id);
  const object = objects.find((o) => o.name === name);
  if (!object) throw new ApiError(404, 'not_found', 'The manifest names no such file.');
  const remaining = () => objects.filter((o) => o.verified_at === null && o.name !== name).length;
  if (upload.dataset_id) throw new ApiError(409, 'upload_complete', 'This upload is complete already.');
  if (!/^image\/png$/i.test(c.req.header('Content-Type') ?? ''))
    throw new ApiError(415, 'unsupported_media_type', 'Send the page as image/png.');
  const length = Number(c.req.header('Content-Length') ?? NaN);
  if (length !== object.bytes) throw new ApiError(400, 'size_mismatch', `This file must be ${object.bytes} bytes, as the manifest says.`);
  const bytes = new Uint8Array(await c.req.arrayBuffer());
  const digest = await sha256Hex(bytes);
  if (bytes.byteLength !== object.bytes || digest !== object.sha256)
    throw new ApiError(
      400,
      'checksum_mismatch',
      'This file is not the one the manifest names (its size or SHA-256 differs); convert the study again.',
    );
  // A second send of a verified object (a retry that crossed its answer) changes nothing.
  if (object.verified_at === null) {
    const key = `${upload.object_prefix}/${name}`;
    await c.env.MONTAGES.put(key, bytes, { httpMetadata: { contentType: 'image/png' }, sha256: digest });
    // The upload may have expired (and been pruned) while the page arrived: then the page goes too.
    if (!(await markVerified(db, upload.id, name))) {
      await c.env.MONTAGES.delete(key);
      throw new ApiError(410, 'upload_expired', 'This upload expired while the file arrived; start the upload again.');
    }
  }
  return send({ name, verified: true, remaining: remaining() });
};

/** Admin: a study converted in the admin's browser, uploaded object by object, resumable, verified. */
export function uploadRoutes(app: Hono<AppEnv>): void {
  define(app, 'POST', '/api/admin/uploads', { policy: ADMIN, body: StartUploadBody, answer: StartedUploadAnswer }, startUpload);

  define(app, 'GET', '/api/admin/uploads/:id', { policy: ADMIN, answer: UploadAnswer }, async (c, { send }) =>
    send({ upload: await describe(c.env.DB, await ownUpload(c)) }),
  );

  for (const path of ['/api/admin/uploads/:id/objects/:name', '/api/admin/uploads/:id/objects/labels/:segmentation/:name'])
    define(app, 'PUT', path, { policy: ADMIN, body: 'bytes', answer: ObjectVerifiedAnswer }, putObject);

  define(app, 'POST', '/api/admin/uploads/:id/complete', { policy: ADMIN, answer: AdminDatasetAnswer }, async (c, { send }) => {
    const db = c.env.DB;
    const upload = await ticketed(c);
    // Completing twice (a double click, a retry) gives the same dataset.
    if (upload.dataset_id) return send({ dataset: datasetSummary((await datasetById(db, upload.dataset_id))!) });
    const objects = await uploadObjects(db, upload.id);
    const missing = objects.filter((o) => o.verified_at === null).map((o) => o.name);
    if (missing.length)
      throw new ApiError(
        409,
        'upload_incomplete',
        `${missing.length} file${missing.length === 1 ? ' has' : 's have'} not arrived yet: ${missing.slice(0, 5).join(', ')}${missing.length > 5 ? ', …' : ''}.`,
      );
    // Every object is there as verified (R2 says so, not only the table), before the dataset exists.
    const heads = await Promise.all(objects.map((o) => c.env.MONTAGES.head(`${upload.object_prefix}/${o.name}`)));
    const lost = objects.find((o, i) => heads[i]?.size !== o.bytes);
    if (lost) throw new ApiError(409, 'upload_incomplete', `${lost.name} is missing from storage; send it again.`);
    const manifest = JSON.parse(upload.manifest) as MontageManifest;
    const json = { httpMetadata: { contentType: 'application/json' } };
    await c.env.MONTAGES.put(`${upload.object_prefix}/manifest.json`, `${upload.manifest}\n`, json);
    const segmentations = uploadSegmentations(upload);
    for (const s of segmentations)
      await c.env.MONTAGES.put(`${segmentationPrefix(upload.object_prefix, s.id)}/manifest.json`, `${JSON.stringify(s.manifest)}\n`, json);
    const datasetId = crypto.randomUUID();
    const actorId = c.var.session.user.id;
    const [completed] = await db.batch([
      completeUploadStatement(db, upload.id, datasetId),
      datasetFromUploadStatement(db, upload.id, datasetId, manifest.modality || 'OT'),
      auditIfChangedStatement(db, {
        actorId,
        action: 'dataset.upload',
        target: datasetId,
        outcome: 'ok',
        detail: {
          title: upload.title,
          upload: upload.id,
          files: montageFiles(manifest).length,
          segmentations: segmentations.map(({ id, title }) => ({ id, title })),
        },
      }),
      segmentationsFromUploadStatement(db, upload.id, datasetId),
    ]);
    if (!completed?.results.length) {
      // Another completion won the race: answer with its dataset.
      const now = await uploadById(db, upload.id);
      if (now?.dataset_id) return send({ dataset: datasetSummary((await datasetById(db, now.dataset_id))!) });
      throw new ApiError(409, 'upload_incomplete', 'The upload could not be completed; start it again.');
    }
    return send({ dataset: datasetSummary((await datasetById(db, datasetId))!) }, 201);
  });

  define(app, 'DELETE', '/api/admin/uploads/:id', { policy: ADMIN, answer: OkAnswer }, async (c, { send }) => {
    const upload = await ownUpload(c);
    if (upload.dataset_id) throw new ApiError(409, 'upload_complete', 'This upload is complete: delete the dataset instead.');
    // R2 first, then the row: a failure leaves the upload to abandon again (or for the prune).
    await deleteFolder(c.env.MONTAGES, upload.object_prefix);
    await c.env.DB.batch([
      deleteUploadStatement(c.env.DB, upload.id),
      auditStatement(c.env.DB, { actorId: c.var.session.user.id, action: 'upload.abandon', target: upload.id, outcome: 'ok' }),
    ]);
    return send({ ok: true });
  });
}
