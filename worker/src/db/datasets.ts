import type { DatasetSummary } from '../../../contracts/api/datasets';
import { montageBytes, type MontageManifest } from '../../../contracts/montage';

/** A dataset row. `manifest` is the montage manifest as JSON text. */
export interface DatasetRow {
  id: string;
  title: string;
  description: string;
  modality: string;
  object_prefix: string;
  manifest: string;
  created_at: number;
  updated_at: number;
}

const COLUMNS = 'id, title, description, modality, object_prefix, manifest, created_at, updated_at';

export function datasetById(db: D1Database, id: string): Promise<DatasetRow | null> {
  return db.prepare(`SELECT ${COLUMNS} FROM datasets WHERE id = ?`).bind(id).first<DatasetRow>();
}

/** Every dataset (admins) or the ones granted to a user, newest first. */
export async function datasetsFor(db: D1Database, userId: string | null): Promise<DatasetRow[]> {
  const statement = userId
    ? db
        .prepare(
          `SELECT ${COLUMNS.split(', ')
            .map((c) => `d.${c}`)
            .join(', ')} FROM datasets d JOIN dataset_grants g ON g.dataset_id = d.id WHERE g.user_id = ? ORDER BY d.created_at DESC, d.id`,
        )
        .bind(userId)
    : db.prepare(`SELECT ${COLUMNS} FROM datasets ORDER BY created_at DESC, id`);
  return (await statement.all<DatasetRow>()).results;
}

/** The R2 prefix of a dataset's objects (the montage route reads no more than this). */
export async function datasetPrefix(db: D1Database, id: string): Promise<string | null> {
  return (
    (await db.prepare('SELECT object_prefix FROM datasets WHERE id = ?').bind(id).first<{ object_prefix: string }>())?.object_prefix ?? null
  );
}

export interface NewDataset {
  id: string;
  title: string;
  description: string;
  modality: string;
  objectPrefix: string;
  /** The manifest as stored in R2, kept as text. */
  manifest: string;
  createdBy: string;
}

export function insertDatasetStatement(db: D1Database, d: NewDataset, now = Date.now()): D1PreparedStatement {
  return db
    .prepare(
      'INSERT INTO datasets (id, title, description, modality, object_prefix, manifest, created_by, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)',
    )
    .bind(d.id, d.title, d.description, d.modality, d.objectPrefix, d.manifest, d.createdBy, now, now);
}

export function updateDatasetStatement(
  db: D1Database,
  id: string,
  d: { title: string; description: string },
  now = Date.now(),
): D1PreparedStatement {
  return db.prepare('UPDATE datasets SET title = ?, description = ?, updated_at = ? WHERE id = ?').bind(d.title, d.description, now, id);
}

/** Deletes the row; its grants and feedback go with it (ON DELETE CASCADE). */
export function deleteDatasetStatement(db: D1Database, id: string): D1PreparedStatement {
  return db.prepare('DELETE FROM datasets WHERE id = ?').bind(id);
}

/** A stored row's manifest (checked when it was registered). */
export function manifestOf(row: Pick<DatasetRow, 'manifest'>): MontageManifest {
  return JSON.parse(row.manifest) as MontageManifest;
}

/** The summary a dataset list shows: never the storage prefix. Pass the manifest when the caller has parsed it already. */
export function datasetSummary(row: DatasetRow, manifest = manifestOf(row)): DatasetSummary {
  return {
    id: row.id,
    title: row.title,
    description: row.description,
    modality: row.modality,
    dims: manifest.dims ?? null,
    spacing: manifest.spacing ?? null,
    encoding: manifest.encoding?.kind ?? null,
    createdAt: row.created_at,
    updatedAt: row.updated_at,
  };
}

/** What a dataset costs in storage: its montage pages and the bytes of pages and thumbnail. */
export function datasetCost(manifest: MontageManifest): { pages: number; bytes: number } {
  return { pages: manifest.pages.length + (manifest.coarse?.pages.length ?? 0), bytes: montageBytes(manifest) };
}
