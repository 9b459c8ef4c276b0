/**
 * Sign-in throttle rows, one per key (an account name at one client address, a client address,
 * or an account's password changes). Every attempt is claimed before the password is checked, in
 * one statement that counts it and returns the count, so parallel guesses cannot all pass on a
 * count read before any of them was written.
 */
export interface ThrottleBudget {
  /** Consecutive failures allowed before each next attempt waits 2^(n - free - 1) s. */
  free: number;
  /** Attempts counted in an hour at most. */
  perHour: number;
}

export const HOUR_MS = 60 * 60 * 1000;
export const MAX_DELAY_MS = 15 * 60 * 1000;

/** The shift that makes the 2^k-second delay (1000 << k), capped where it passes the 15 minutes. */
const SHIFT_CAP = 10;

/**
 * Claims an attempt: counts it and, once the free failures are used, sets the wait before the next
 * one, in one statement. Returns the attempt's number, or null when the key must wait (nothing counted).
 */
export function claimStatement(db: D1Database, key: string, budget: ThrottleBudget, now: number): D1PreparedStatement {
  return db
    .prepare(
      `INSERT INTO login_throttle (username_key, failures, window_start, hour_failures, last_failure_at, locked_until, denied)
       VALUES (?1, 1, ?2, 1, ?2, 0, 0)
       ON CONFLICT (username_key) DO UPDATE SET
         failures = failures + 1,
         window_start = CASE WHEN ?2 >= window_start + ${HOUR_MS} THEN ?2 ELSE window_start END,
         hour_failures = CASE WHEN ?2 >= window_start + ${HOUR_MS} THEN 1 ELSE hour_failures + 1 END,
         last_failure_at = ?2,
         locked_until = CASE WHEN failures + 1 > ?3 THEN ?2 + MIN(${MAX_DELAY_MS}, 1000 << MIN(failures - ?3, ${SHIFT_CAP})) ELSE 0 END
       WHERE (failures < ?3 OR locked_until <= ?2) AND (hour_failures < ?4 OR ?2 >= window_start + ${HOUR_MS})
       RETURNING failures, denied`,
    )
    .bind(key, now, budget.free, budget.perHour);
}

/** A refused attempt: counted as denied (for the one audit row a window gets); the wait, and whether it is the window's first. */
export async function denyAttempt(
  db: D1Database,
  key: string,
  budget: ThrottleBudget,
  now: number,
): Promise<{ waitMs: number; first: boolean }> {
  const row = await db
    .prepare(
      'UPDATE login_throttle SET denied = denied + 1 WHERE username_key = ? RETURNING denied, locked_until, window_start, hour_failures',
    )
    .bind(key)
    .first<{ denied: number; locked_until: number; window_start: number; hour_failures: number }>();
  if (!row) return { waitMs: 1000, first: true };
  const hourly = row.hour_failures >= budget.perHour && now < row.window_start + HOUR_MS ? row.window_start + HOUR_MS - now : 0;
  return { waitMs: Math.max(1000, hourly, row.locked_until - now), first: row.denied === 1 };
}

/** Takes `count` denied attempts off a key's tally once they are reported (others may have come meanwhile). */
export function reportedStatement(db: D1Database, key: string, count: number): D1PreparedStatement {
  return db.prepare('UPDATE login_throttle SET denied = MAX(0, denied - ?) WHERE username_key = ?').bind(count, key);
}

/** A success: the account's consecutive count starts again (its hourly count stays). */
export function clearStatement(db: D1Database, key: string): D1PreparedStatement {
  return db.prepare('UPDATE login_throttle SET failures = 0, locked_until = 0 WHERE username_key = ?').bind(key);
}

/** A success from an address: its own claim is taken back, so only failures use the address's budget. */
export function refundStatement(db: D1Database, key: string): D1PreparedStatement {
  return db
    .prepare('UPDATE login_throttle SET failures = MAX(0, failures - 1), hour_failures = MAX(0, hour_failures - 1) WHERE username_key = ?')
    .bind(key);
}

/** Removes rows untouched for a day and no longer locked. */
export async function pruneThrottle(db: D1Database, now: number): Promise<number> {
  const result = await db
    .prepare('DELETE FROM login_throttle WHERE last_failure_at < ? AND locked_until < ?')
    .bind(now - 24 * HOUR_MS, now)
    .run();
  return result.meta.changes ?? 0;
}
