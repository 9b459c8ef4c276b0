/**
 * Fixed-window counters (the rate_windows table): a key's count in the window that began at
 * `window_start`; a use after the window's end starts a new one, keeping the ended window's count
 * in `carry`. Each use is counted and answered in one statement, so parallel requests are counted
 * one by one.
 */
export interface WindowUse {
  /** This use's number in its window (1: the first). */
  count: number;
  /** Uses in the previous window, when this use began a new one (0 otherwise). */
  carry: number;
  windowStart: number;
}

const USE = `INSERT INTO rate_windows (key, window_start, count, carry) VALUES (?1, ?2, 1, 0)
  ON CONFLICT (key) DO UPDATE SET
    carry = CASE WHEN ?2 >= window_start + ?3 THEN count ELSE 0 END,
    count = CASE WHEN ?2 >= window_start + ?3 THEN 1 ELSE count + 1 END,
    window_start = CASE WHEN ?2 >= window_start + ?3 THEN ?2 ELSE window_start END`;

/** Counts a use of `key` in windows of `windowMs`, whatever the count. */
export async function countUse(db: D1Database, key: string, windowMs: number, now: number): Promise<WindowUse> {
  const row = await db
    .prepare(`${USE} RETURNING count, carry, window_start`)
    .bind(key, now, windowMs)
    .first<{ count: number; carry: number; window_start: number }>();
  return { count: row!.count, carry: row!.carry, windowStart: row!.window_start };
}

/**
 * Counts a use of `key` only while its window has room for it (`limit` uses a window): a statement
 * that changes one row (and returns the count) when there is room, and none (nothing counted)
 * otherwise, then windowEnd says when the window ends. Placed first in a write's own batch, the
 * statements after it that check `changes() = 1` write only when it counted.
 */
export function claimStatement(db: D1Database, key: string, budget: { limit: number; windowMs: number }, now: number): D1PreparedStatement {
  return db.prepare(`${USE} WHERE ?2 >= window_start + ?3 OR count < ?4 RETURNING count`).bind(key, now, budget.windowMs, budget.limit);
}

/** When the key's window ends (a refused claim's Retry-After). */
export async function windowEnd(db: D1Database, key: string, budget: { windowMs: number }, now: number): Promise<number> {
  const window = await db.prepare('SELECT window_start FROM rate_windows WHERE key = ?').bind(key).first<{ window_start: number }>();
  return (window?.window_start ?? now) + budget.windowMs;
}

/**
 * The windows that ended before `before` and are not yet reported: removed, each with its count
 * (for the hourly housekeeping to report what it did not log one by one).
 */
export async function takeEndedWindows(
  db: D1Database,
  prefix: string,
  windowMs: number,
  before: number,
): Promise<Array<{ key: string; count: number; windowStart: number }>> {
  const { results } = await db
    .prepare(
      'DELETE FROM rate_windows WHERE substr(key, 1, length(?1)) = ?1 AND window_start + ?2 <= ?3 RETURNING key, count, window_start',
    )
    .bind(prefix, windowMs, before)
    .all<{ key: string; count: number; window_start: number }>();
  return results.map((r) => ({ key: r.key, count: r.count, windowStart: r.window_start }));
}

/** Removes windows that began more than a day ago (every budget's window is shorter). */
export async function pruneRateWindows(db: D1Database, now: number): Promise<number> {
  return (
    (
      await db
        .prepare('DELETE FROM rate_windows WHERE window_start < ?')
        .bind(now - 24 * 60 * 60 * 1000)
        .run()
    ).meta.changes ?? 0
  );
}
