/** Uploads from the admin page (migrations 0007, 0010): the upload, its objects and whether each arrived intact. */
import type { SegmentationManifest } from '../../../contracts/segmentation';

export interface UploadRow {
  id: string;
  ticket_hash: string;
  created_by: string;
  title: string;
  description: string;
  object_prefix: string;
  manifest: string;
  manifest_hash: string;
  dataset_id: string | null;
  created_at: number;
  expires_at: number;
  /** The segmentations it carries: a JSON array of {id, title, manifest} (migration 0010). */
  segmentations: string;
}

/** One segmentation an upload carries, as the Worker checked it. */
export interface UploadSegmentation {
  id: string;
  title: string;
  manifest: SegmentationManifest;
}

export const uploadSegmentations = (row: Pick<UploadRow, 'segmentations'>): UploadSegmentation[] =>
  JSON.parse(row.segmentations) as UploadSegmentation[];

export interface UploadObjectRow {
  name: string;
  bytes: number;
  sha256: string;
  verified_at: number | null;
}

const COLUMNS =
  'id, ticket_hash, created_by, title, description, object_prefix, manifest, manifest_hash, dataset_id, created_at, expires_at, segmentations';

export function uploadById(db: D1Database, id: string): Promise<UploadRow | null> {
  return db.prepare(`SELECT ${COLUMNS} FROM uploads WHERE id = ?`).bind(id).first<UploadRow>();
}

/** An admin's live, unfinished upload of exactly this manifest (resumed instead of started again). */
export function liveUploadOf(db: D1Database, createdBy: string, manifestHash: string, now = Date.now()): Promise<UploadRow | null> {
  return db
    .prepare(
      `SELECT ${COLUMNS} FROM uploads WHERE created_by = ? AND manifest_hash = ? AND dataset_id IS NULL AND expires_at > ? ORDER BY created_at DESC LIMIT 1`,
    )
    .bind(createdBy, manifestHash, now)
    .first<UploadRow>();
}

export async function uploadObjects(db: D1Database, uploadId: string): Promise<UploadObjectRow[]> {
  return (
    await db
      .prepare('SELECT name, bytes, sha256, verified_at FROM upload_objects WHERE upload_id = ? ORDER BY name')
      .bind(uploadId)
      .all<UploadObjectRow>()
  ).results;
}

/** Rows per INSERT: four parameters each, under D1's 100 bound parameters. */
const ROWS_PER_INSERT = 24;

/** The statements that make an upload and list its objects. */
export function newUploadStatements(
  db: D1Database,
  u: Omit<UploadRow, 'dataset_id'>,
  objects: Array<Pick<UploadObjectRow, 'name' | 'bytes' | 'sha256'>>,
): D1PreparedStatement[] {
  const statements = [
    db
      .prepare(`INSERT INTO uploads (${COLUMNS}) VALUES (?, ?, ?, ?, ?, ?, ?, ?, NULL, ?, ?, ?)`)
      .bind(
        u.id,
        u.ticket_hash,
        u.created_by,
        u.title,
        u.description,
        u.object_prefix,
        u.manifest,
        u.manifest_hash,
        u.created_at,
        u.expires_at,
        u.segmentations,
      ),
  ];
  for (let i = 0; i < objects.length; i += ROWS_PER_INSERT) {
    const rows = objects.slice(i, i + ROWS_PER_INSERT);
    statements.push(
      db
        .prepare(`INSERT INTO upload_objects (upload_id, name, bytes, sha256) VALUES ${rows.map(() => '(?, ?, ?, ?)').join(', ')}`)
        .bind(...rows.flatMap((o) => [u.id, o.name, o.bytes, o.sha256])),
    );
  }
  return statements;
}

/** A resumed upload: a fresh ticket (the old one stops working), a fresh expiry, and the title and description sent this time. */
export function resumeUploadStatement(
  db: D1Database,
  id: string,
  r: { ticketHash: string; expiresAt: number; title: string; description: string },
): D1PreparedStatement {
  return db
    .prepare('UPDATE uploads SET ticket_hash = ?, expires_at = ?, title = ?, description = ? WHERE id = ?')
    .bind(r.ticketHash, r.expiresAt, r.title, r.description, id);
}

/** Marks an object as arrived intact, only while its upload is live: false when the upload expired or is gone. */
export async function markVerified(db: D1Database, uploadId: string, name: string, now = Date.now()): Promise<boolean> {
  const result = await db
    .prepare(
      'UPDATE upload_objects SET verified_at = COALESCE(verified_at, ?1) WHERE upload_id = ?2 AND name = ?3 AND EXISTS (SELECT 1 FROM uploads WHERE id = ?2 AND expires_at > ?1)',
    )
    .bind(now, uploadId, name)
    .run();
  return (result.meta.changes ?? 0) === 1;
}

/**
 * Marks an upload complete with its dataset, only while it is live, unfinished and every object
 * verified: of two completions at once, exactly one changes the row (it returns the id).
 */
export function completeUploadStatement(db: D1Database, uploadId: string, datasetId: string, now = Date.now()): D1PreparedStatement {
  return db
    .prepare(
      'UPDATE uploads SET dataset_id = ? WHERE id = ? AND dataset_id IS NULL AND expires_at > ? AND NOT EXISTS (SELECT 1 FROM upload_objects WHERE upload_id = ? AND verified_at IS NULL) RETURNING id',
    )
    .bind(datasetId, uploadId, now, uploadId);
}

export function deleteUploadStatement(db: D1Database, id: string): D1PreparedStatement {
  return db.prepare('DELETE FROM uploads WHERE id = ?').bind(id);
}

/** Unfinished uploads past their expiry (the housekeeping removes them and their objects). */
export async function expiredUploads(db: D1Database, now = Date.now()): Promise<Array<Pick<UploadRow, 'id' | 'object_prefix'>>> {
  return (
    await db
      .prepare('SELECT id, object_prefix FROM uploads WHERE dataset_id IS NULL AND expires_at <= ? LIMIT 100')
      .bind(now)
      .all<Pick<UploadRow, 'id' | 'object_prefix'>>()
  ).results;
}

/** Completed uploads' rows, a day after (the dataset holds all that matters by then). */
export async function pruneCompletedUploads(db: D1Database, now = Date.now()): Promise<void> {
  await db
    .prepare('DELETE FROM uploads WHERE dataset_id IS NOT NULL AND created_at <= ?')
    .bind(now - 24 * 3600_000)
    .run();
}

/** The dataset a completed upload becomes, made in the same batch only where the completion took. */
export function datasetFromUploadStatement(
  db: D1Database,
  uploadId: string,
  datasetId: string,
  modality: string,
  now = Date.now(),
): D1PreparedStatement {
  return db
    .prepare(
      'INSERT INTO datasets (id, title, description, modality, object_prefix, manifest, created_by, created_at, updated_at) SELECT ?, title, description, ?, object_prefix, manifest, created_by, ?, ? FROM uploads WHERE id = ? AND dataset_id = ?',
    )
    .bind(datasetId, modality, now, now, uploadId, datasetId);
}

/** The segmentation rows of a completed upload's dataset, from its list (nothing when another completion won). */
export function segmentationsFromUploadStatement(
  db: D1Database,
  uploadId: string,
  datasetId: string,
  now = Date.now(),
): D1PreparedStatement {
  return db
    .prepare(
      "INSERT INTO segmentations (id, dataset_id, title, manifest, created_by, created_at) SELECT json_extract(s.value, '$.id'), u.dataset_id, json_extract(s.value, '$.title'), json_extract(s.value, '$.manifest'), u.created_by, ? FROM uploads u, json_each(u.segmentations) s WHERE u.id = ? AND u.dataset_id = ?",
    )
    .bind(now, uploadId, datasetId);
}
