import type { Verdict, VerdictEntry } from '../../../contracts/api/verdicts';

/** A verdict as stored, the reviewer's user name joined in. */
export interface VerdictRow {
  id: string;
  segmentation_id: string;
  segment_value: number;
  user_id: string | null;
  verdict: Verdict;
  comment: string;
  mark_id: string | null;
  updated_at: number;
  author: string | null;
}

const SELECT = `SELECT v.id, v.segmentation_id, v.segment_value, v.user_id, v.verdict, v.comment, v.mark_id, v.updated_at, u.username AS author
  FROM segment_verdicts v LEFT JOIN users u ON u.id = v.user_id`;

/** A dataset's verdicts, by segmentation, segment and time. */
export async function verdictsOf(db: D1Database, datasetId: string): Promise<VerdictRow[]> {
  return (
    await db
      .prepare(`${SELECT} WHERE v.dataset_id = ? ORDER BY v.segmentation_id, v.segment_value, v.updated_at, v.id`)
      .bind(datasetId)
      .all<VerdictRow>()
  ).results;
}

/** One reviewer's verdict on one segment, or null. */
export function verdictOf(db: D1Database, segmentationId: string, value: number, userId: string): Promise<VerdictRow | null> {
  return db
    .prepare(`${SELECT} WHERE v.segmentation_id = ? AND v.segment_value = ? AND v.user_id = ?`)
    .bind(segmentationId, value, userId)
    .first<VerdictRow>();
}

export interface NewVerdict {
  id: string;
  datasetId: string;
  segmentationId: string;
  value: number;
  userId: string;
  verdict: Verdict;
  comment: string;
  mark: string | null;
}

/** Sets a reviewer's verdict on a segment: made, or replaced (one per reviewer and segment). */
export function upsertVerdictStatement(db: D1Database, v: NewVerdict, now = Date.now()): D1PreparedStatement {
  return db
    .prepare(
      `INSERT INTO segment_verdicts (id, dataset_id, segmentation_id, segment_value, user_id, verdict, comment, mark_id, created_at, updated_at)
       VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)
       ON CONFLICT (segmentation_id, segment_value, user_id) DO UPDATE SET
         verdict = excluded.verdict, comment = excluded.comment, mark_id = excluded.mark_id, updated_at = excluded.updated_at`,
    )
    .bind(v.id, v.datasetId, v.segmentationId, v.value, v.userId, v.verdict, v.comment, v.mark, now, now);
}

export function deleteVerdictStatement(db: D1Database, segmentationId: string, value: number, userId: string): D1PreparedStatement {
  return db
    .prepare('DELETE FROM segment_verdicts WHERE segmentation_id = ? AND segment_value = ? AND user_id = ?')
    .bind(segmentationId, value, userId);
}

/** A row as its reader gets it. */
export function verdictFor(row: VerdictRow, me: string): VerdictEntry {
  return {
    segmentation: row.segmentation_id,
    segment: row.segment_value,
    verdict: row.verdict,
    comment: row.comment,
    mark: row.mark_id,
    author: row.author,
    mine: row.user_id === me,
    updatedAt: row.updated_at,
  };
}
