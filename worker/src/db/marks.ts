import { MAX_MARKS_PER_USER, type Mark, type NewMark } from '../../../contracts/api/marks';

/** A mark as stored: points as JSON text, the author's user name joined in. */
export interface MarkRow {
  id: string;
  dataset_id: string;
  user_id: string | null;
  kind: Mark['kind'];
  plane: Mark['plane'];
  points: string;
  label: string;
  note: string;
  colour: string;
  view_state: string;
  created_at: number;
  updated_at: number;
  author: string | null;
}

const SELECT = `SELECT m.id, m.dataset_id, m.user_id, m.kind, m.plane, m.points, m.label, m.note, m.colour, m.view_state, m.created_at, m.updated_at, u.username AS author
  FROM marks m LEFT JOIN users u ON u.id = m.user_id`;

export function markFor(row: MarkRow, userId: string): Mark {
  return {
    id: row.id,
    kind: row.kind,
    plane: row.plane,
    points: JSON.parse(row.points) as Mark['points'],
    label: row.label,
    note: row.note,
    colour: row.colour,
    view: row.view_state,
    author: row.author,
    mine: row.user_id === userId,
    createdAt: row.created_at,
    updatedAt: row.updated_at,
  };
}

export type MarkEvent = 'mark.created' | 'mark.updated' | 'mark.deleted';

/**
 * What an event's insert returns: its seq (`cursor`) and the dataset's event before it (`after`),
 * read in the change's own transaction, as a push to the room needs them.
 */
const PLACE = `RETURNING seq AS cursor,
  (SELECT coalesce(max(p.seq), 0) FROM dataset_events p WHERE p.dataset_id = dataset_events.dataset_id AND p.seq < dataset_events.seq) AS after`;

/** The dataset's change log row that tells live readers (and reconnecting ones) what changed; returns its EventPlace. */
export function eventStatement(db: D1Database, datasetId: string, kind: MarkEvent, subject: string, now = Date.now()): D1PreparedStatement {
  return db
    .prepare(`INSERT INTO dataset_events (dataset_id, kind, subject, at) VALUES (?, ?, ?, ?) ${PLACE}`)
    .bind(datasetId, kind, subject, now);
}

/**
 * Inserts a mark unless the user already keeps MAX_MARKS_PER_USER on this dataset (checked in the
 * same statement, so parallel posts cannot pass it) or the id exists; placed right after the write
 * budget's claim in the same batch (budgets.ts writeClaimStatement), only when that claim counted.
 */
export function insertMarkStatement(db: D1Database, datasetId: string, userId: string, m: NewMark, now = Date.now()): D1PreparedStatement {
  return db
    .prepare(
      `INSERT INTO marks (id, dataset_id, user_id, kind, plane, points, label, note, colour, view_state, created_at, updated_at)
       SELECT ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?11
       WHERE changes() = 1 AND (SELECT count(*) FROM marks WHERE dataset_id = ?2 AND user_id = ?3) < ?12
       ON CONFLICT (id) DO NOTHING`,
    )
    .bind(m.id, datasetId, userId, m.kind, m.plane, JSON.stringify(m.points), m.label, m.note, m.colour, m.view, now, MAX_MARKS_PER_USER);
}

/** The event of an insert, written only when the insert happened (same batch, right after it); returns its EventPlace, or no row. */
export function createdEventStatement(db: D1Database, datasetId: string, markId: string, now = Date.now()): D1PreparedStatement {
  return db
    .prepare(`INSERT INTO dataset_events (dataset_id, kind, subject, at) SELECT ?1, 'mark.created', ?2, ?3 WHERE changes() = 1 ${PLACE}`)
    .bind(datasetId, markId, now);
}

/** A mark as it is now (in a batch, the change before it included). */
export function markStatement(db: D1Database, datasetId: string, id: string): D1PreparedStatement {
  return db.prepare(`${SELECT} WHERE m.dataset_id = ? AND m.id = ?`).bind(datasetId, id);
}

export function markById(db: D1Database, datasetId: string, id: string): Promise<MarkRow | null> {
  return markStatement(db, datasetId, id).first<MarkRow>();
}

/** Where a change sits in the dataset's event log: its event's seq (`cursor`) and the dataset's event before it (`after`, 0 for none), as its event's insert returns them. */
export interface EventPlace {
  after: number;
  cursor: number;
}

/** Whether any dataset has a mark with this id. */
export async function markExists(db: D1Database, id: string): Promise<boolean> {
  return (await db.prepare('SELECT 1 AS one FROM marks WHERE id = ?').bind(id).first()) !== null;
}

/** A dataset's marks, oldest first. */
const OF_DATASET = `${SELECT} WHERE m.dataset_id = ? ORDER BY m.created_at, m.id`;

export async function marksOf(db: D1Database, datasetId: string): Promise<MarkRow[]> {
  return (await db.prepare(OF_DATASET).bind(datasetId).all<MarkRow>()).results;
}

export async function markCount(db: D1Database, datasetId: string, userId: string): Promise<number> {
  return (
    (await db.prepare('SELECT count(*) AS n FROM marks WHERE dataset_id = ? AND user_id = ?').bind(datasetId, userId).first<number>('n')) ??
    0
  );
}

export function updateMarkStatement(db: D1Database, row: MarkRow, now = Date.now()): D1PreparedStatement {
  return db
    .prepare('UPDATE marks SET points = ?, label = ?, note = ?, colour = ?, updated_at = ? WHERE id = ? AND dataset_id = ?')
    .bind(row.points, row.label, row.note, row.colour, now, row.id, row.dataset_id);
}

export function deleteMarkStatement(db: D1Database, datasetId: string, id: string): D1PreparedStatement {
  return db.prepare('DELETE FROM marks WHERE dataset_id = ? AND id = ?').bind(datasetId, id);
}

/** Every mark of a dataset and the cursor they are current at, read together (one batch: one snapshot). */
export async function allMarks(db: D1Database, datasetId: string): Promise<{ rows: MarkRow[]; cursor: number }> {
  const [rows, top] = await db.batch([
    db.prepare(OF_DATASET).bind(datasetId),
    db.prepare('SELECT coalesce(max(seq), 0) AS seq FROM dataset_events WHERE dataset_id = ?').bind(datasetId),
  ]);
  return { rows: rows!.results as MarkRow[], cursor: (top!.results[0] as { seq: number }).seq };
}

/**
 * What changed after a cursor: the marks created or changed since (as they are now) and the ids of
 * those gone, and the new cursor. A mark made and deleted in between is only "deleted".
 */
export async function marksChangedAfter(
  db: D1Database,
  datasetId: string,
  after: number,
): Promise<{ rows: MarkRow[]; deleted: string[]; cursor: number }> {
  const [events, rows] = await db.batch([
    db
      .prepare(
        "SELECT max(seq) AS seq, subject FROM dataset_events WHERE dataset_id = ? AND seq > ? AND kind LIKE 'mark.%' GROUP BY subject",
      )
      .bind(datasetId, after),
    db
      .prepare(
        `${SELECT} WHERE m.dataset_id = ?1 AND m.id IN (SELECT subject FROM dataset_events WHERE dataset_id = ?1 AND seq > ?2 AND kind LIKE 'mark.%') ORDER BY m.created_at, m.id`,
      )
      .bind(datasetId, after),
  ]);
  const changed = events!.results as Array<{ seq: number; subject: string }>;
  const present = new Set((rows!.results as MarkRow[]).map((r) => r.id));
  const cursor = changed.reduce((top, e) => Math.max(top, e.seq), after);
  return { rows: rows!.results as MarkRow[], deleted: changed.filter((e) => !present.has(e.subject)).map((e) => e.subject), cursor };
}
