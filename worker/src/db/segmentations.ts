import type { SegmentationManifest } from '../../../contracts/segmentation';

/** A segmentation row; `manifest` is its manifest as JSON text (checked when it was registered). */
export interface SegmentationRow {
  id: string;
  dataset_id: string;
  title: string;
  manifest: string;
  created_at: number;
}

const COLUMNS = 'id, dataset_id, title, manifest, created_at';

/** A dataset's segmentations, oldest first. */
export async function segmentationsOf(db: D1Database, datasetId: string): Promise<SegmentationRow[]> {
  return (
    await db
      .prepare(`SELECT ${COLUMNS} FROM segmentations WHERE dataset_id = ? ORDER BY created_at, id`)
      .bind(datasetId)
      .all<SegmentationRow>()
  ).results;
}

/** Whether a dataset has this segmentation (the label route serves no other folder). */
export async function hasSegmentation(db: D1Database, datasetId: string, id: string): Promise<boolean> {
  return (await db.prepare('SELECT 1 AS one FROM segmentations WHERE dataset_id = ? AND id = ?').bind(datasetId, id).first()) !== null;
}

export function segmentationManifestOf(row: Pick<SegmentationRow, 'manifest'>): SegmentationManifest {
  return JSON.parse(row.manifest) as SegmentationManifest;
}

/** A dataset's segmentation row, or null. */
export function segmentationById(db: D1Database, datasetId: string, id: string): Promise<SegmentationRow | null> {
  return db.prepare(`SELECT ${COLUMNS} FROM segmentations WHERE dataset_id = ? AND id = ?`).bind(datasetId, id).first<SegmentationRow>();
}
