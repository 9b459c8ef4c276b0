import type { FeedbackSummary, NewFeedback, RankSummary } from '../../../contracts/api/feedback';

/** A feedback row: one reviewer's ranks and comments on one dataset, with the view they saw. */
export interface FeedbackRow extends Omit<NewFeedback, 'view' | 'marks'> {
  /** The cited marks' ids, as JSON text. */
  marks: string;
  seq: number;
  id: string;
  dataset_id: string;
  user_id: string | null;
  idempotency_key: string;
  view_state: string;
  created_at: number;
  /** The submitting account's user name (null once the account is deleted), whatever name was typed. */
  account: string | null;
}

const COLUMNS = 'seq, id, dataset_id, user_id, idempotency_key, name, email, phone, quality, feature, comments, view_state, created_at';
/** The columns with the submitting account's user name joined in. */
const WITH_ACCOUNT = `SELECT ${COLUMNS.split(', ')
  .map((c) => `f.${c}`)
  .join(
    ', ',
  )}, u.username AS account, (SELECT json_group_array(mark_id) FROM feedback_marks WHERE feedback_id = f.id) AS marks FROM feedback f LEFT JOIN users u ON u.id = f.user_id`;

/**
 * Inserts an entry unless this dataset already has one with the key. Returns the row and whether
 * this call made it; a concurrent twin loses the insert and reads the winner's row.
 */
export async function insertFeedback(
  db: D1Database,
  datasetId: string,
  userId: string,
  key: string,
  entry: NewFeedback,
  now = Date.now(),
): Promise<{ row: FeedbackRow; created: boolean }> {
  const id = crypto.randomUUID();
  // The entry and its citations in one batch; the citations only when this call made the entry.
  const [inserted] = await db.batch<Omit<FeedbackRow, 'marks'>>([
    db
      .prepare(
        `INSERT INTO feedback (id, dataset_id, user_id, idempotency_key, name, email, phone, quality, feature, comments, view_state, created_at)
         VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)
         ON CONFLICT (dataset_id, idempotency_key) DO NOTHING
         RETURNING ${COLUMNS}, (SELECT username FROM users WHERE id = user_id) AS account`,
      )
      .bind(
        id,
        datasetId,
        userId,
        key,
        entry.name,
        entry.email,
        entry.phone,
        entry.quality,
        entry.feature,
        entry.comments,
        entry.view,
        now,
      ),
    db
      .prepare(
        'INSERT INTO feedback_marks (feedback_id, mark_id) SELECT ?1, m.id FROM marks m WHERE m.dataset_id = ?2 AND m.id IN (SELECT value FROM json_each(?3)) AND changes() = 1',
      )
      .bind(id, datasetId, JSON.stringify(entry.marks)),
  ]);
  const made = inserted?.results[0];
  if (made) return { row: { ...made, marks: JSON.stringify(entry.marks) }, created: true };
  const existing = await db
    .prepare(`${WITH_ACCOUNT} WHERE f.dataset_id = ? AND f.idempotency_key = ?`)
    .bind(datasetId, key)
    .first<FeedbackRow>();
  if (!existing) throw new Error('feedback insert neither inserted nor found a row');
  return { row: existing, created: false };
}

/** How many of these ids name marks of the dataset (a submission cites only its own study's marks). */
export async function citableCount(db: D1Database, datasetId: string, ids: readonly string[]): Promise<number> {
  if (!ids.length) return 0;
  return (
    (await db
      .prepare('SELECT count(*) AS n FROM marks WHERE dataset_id = ? AND id IN (SELECT value FROM json_each(?))')
      .bind(datasetId, JSON.stringify(ids))
      .first<number>('n')) ?? 0
  );
}

/** Is a stored row the same submission as this one (a retry), by the same user? */
export function sameSubmission(row: FeedbackRow, userId: string, entry: NewFeedback): boolean {
  return (
    row.user_id === userId &&
    row.name === entry.name &&
    row.email === entry.email &&
    row.phone === entry.phone &&
    row.quality === entry.quality &&
    row.feature === entry.feature &&
    row.comments === entry.comments &&
    row.view_state === entry.view
  );
}

/** Entries after a cursor, oldest first, and how many the dataset has in all (so clients see deletions). */
export async function feedbackAfter(
  db: D1Database,
  datasetId: string,
  after: number,
  limit: number,
): Promise<{ rows: FeedbackRow[]; total: number }> {
  const [page, count] = await db.batch([
    db.prepare(`${WITH_ACCOUNT} WHERE f.dataset_id = ? AND f.seq > ? ORDER BY f.seq LIMIT ?`).bind(datasetId, after, limit),
    db.prepare('SELECT count(*) AS n FROM feedback WHERE dataset_id = ?').bind(datasetId),
  ]);
  return { rows: (page!.results as unknown as FeedbackRow[]) ?? [], total: (count!.results[0] as { n: number }).n };
}

/** The newest `count` entries, oldest of them first, and the dataset's total. */
export async function newestFeedback(db: D1Database, datasetId: string, count: number): Promise<{ rows: FeedbackRow[]; total: number }> {
  const [page, total] = await db.batch([
    db.prepare(`SELECT * FROM (${WITH_ACCOUNT} WHERE f.dataset_id = ? ORDER BY f.seq DESC LIMIT ?) ORDER BY seq`).bind(datasetId, count),
    db.prepare('SELECT count(*) AS n FROM feedback WHERE dataset_id = ?').bind(datasetId),
  ]);
  return { rows: page!.results as unknown as FeedbackRow[], total: (total!.results[0] as { n: number }).n };
}

/** Every entry of a dataset, oldest first (the CSV export). */
export async function allFeedback(db: D1Database, datasetId: string): Promise<FeedbackRow[]> {
  return (await db.prepare(`${WITH_ACCOUNT} WHERE f.dataset_id = ? ORDER BY f.seq`).bind(datasetId).all<FeedbackRow>()).results;
}

/** Deletes one entry (an admin's moderation; the caller audits it in the same batch). */
export function deleteFeedbackStatement(db: D1Database, datasetId: string, id: string): D1PreparedStatement {
  return db.prepare('DELETE FROM feedback WHERE id = ? AND dataset_id = ?').bind(id, datasetId);
}

export function feedbackById(db: D1Database, datasetId: string, id: string): Promise<FeedbackRow | null> {
  return db.prepare(`${WITH_ACCOUNT} WHERE f.dataset_id = ? AND f.id = ?`).bind(datasetId, id).first<FeedbackRow>();
}

/** Count, mean, standard deviation and range of both ranks, computed by the database. */
export async function feedbackSummary(db: D1Database, datasetId: string): Promise<FeedbackSummary> {
  const row = await db
    .prepare(
      `SELECT count(*) AS n,
              avg(quality) AS qm, sum(quality * quality) AS qs, min(quality) AS qmin, max(quality) AS qmax,
              avg(feature) AS fm, sum(feature * feature) AS fs, min(feature) AS fmin, max(feature) AS fmax
       FROM feedback WHERE dataset_id = ?`,
    )
    .bind(datasetId)
    .first<{
      n: number;
      qm: number | null;
      qs: number | null;
      qmin: number | null;
      qmax: number | null;
      fm: number | null;
      fs: number | null;
      fmin: number | null;
      fmax: number | null;
    }>();
  const n = row?.n ?? 0;
  const rank = (mean: number | null, squares: number | null, min: number | null, max: number | null): RankSummary => ({
    mean,
    // Ranks are integers up to 100, so the sum of squares is exact and this form loses nothing.
    sd: n >= 2 && mean !== null && squares !== null ? Math.sqrt(Math.max(0, (squares - n * mean * mean) / (n - 1))) : null,
    min,
    max,
  });
  return {
    count: n,
    quality: rank(row?.qm ?? null, row?.qs ?? null, row?.qmin ?? null, row?.qmax ?? null),
    feature: rank(row?.fm ?? null, row?.fs ?? null, row?.fmin ?? null, row?.fmax ?? null),
  };
}
