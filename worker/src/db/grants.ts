/** Grants: which user may see which dataset. */

/** The grants, optionally of one user or one dataset, by dataset title and username. */
export async function listGrants(db: D1Database, filter: { userId: string | null; datasetId: string | null }) {
  const { results } = await db
    .prepare(
      `SELECT g.dataset_id AS datasetId, g.user_id AS userId, u.username, d.title, g.granted_at AS grantedAt
       FROM dataset_grants g JOIN users u ON u.id = g.user_id JOIN datasets d ON d.id = g.dataset_id
       WHERE (?1 IS NULL OR g.user_id = ?1) AND (?2 IS NULL OR g.dataset_id = ?2) ORDER BY d.title, u.username`,
    )
    .bind(filter.userId, filter.datasetId)
    .all<{ datasetId: string; userId: string; username: string; title: string; grantedAt: number }>();
  return results;
}

export function grantStatement(
  db: D1Database,
  datasetId: string,
  userId: string,
  grantedBy: string,
  now = Date.now(),
): D1PreparedStatement {
  return db
    .prepare('INSERT INTO dataset_grants (dataset_id, user_id, granted_by, granted_at) VALUES (?, ?, ?, ?) ON CONFLICT DO NOTHING')
    .bind(datasetId, userId, grantedBy, now);
}

export function revokeStatement(db: D1Database, datasetId: string, userId: string): D1PreparedStatement {
  return db.prepare('DELETE FROM dataset_grants WHERE dataset_id = ? AND user_id = ?').bind(datasetId, userId);
}

/** Whether this user holds a grant on this dataset (the montage route's check at every page fetch). */
export async function hasGrant(db: D1Database, datasetId: string, userId: string): Promise<boolean> {
  return (
    (await db.prepare('SELECT 1 AS one FROM dataset_grants WHERE dataset_id = ? AND user_id = ?').bind(datasetId, userId).first()) !== null
  );
}

/** Whether a dataset exists and whether this user holds a grant on it, as one statement (for batches: read its row with accessOf). */
export function datasetAccessStatement(db: D1Database, datasetId: string, userId: string): D1PreparedStatement {
  return db
    .prepare(
      'SELECT EXISTS (SELECT 1 FROM datasets WHERE id = ?1) AS present, EXISTS (SELECT 1 FROM dataset_grants WHERE dataset_id = ?1 AND user_id = ?2) AS granted',
    )
    .bind(datasetId, userId);
}

/** datasetAccessStatement's row as booleans. */
export const accessOf = (row: { present: number; granted: number } | null | undefined) => ({
  present: row?.present === 1,
  granted: row?.granted === 1,
});

/** Whether a dataset exists and whether this user holds a grant on it, in one query. */
export async function datasetAccess(db: D1Database, datasetId: string, userId: string): Promise<{ present: boolean; granted: boolean }> {
  return accessOf(await datasetAccessStatement(db, datasetId, userId).first<{ present: number; granted: number }>());
}
