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
    ? db.prepare(`SELECT ${COLUMNS.split(', ').map((c) => `d.${c}`).join(', ')} FROM datasets d JOIN dataset_grants g ON g.dataset_id = d.id WHERE g.user_id = ? ORDER BY d.created_at DESC, d.id`).bind(userId)
    : db.prepare(`SELECT ${COLUMNS} FROM datasets ORDER BY created_at DESC, id`);
  return (await statement.all<DatasetRow>()).results;
}

/** The summary a dataset list shows: never the storage prefix. */
export function datasetSummary(row: DatasetRow) {
  const manifest = JSON.parse(row.manifest) as { dims?: number[]; spacing?: number[]; encoding?: { kind: string } };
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
