/**
 * Sign-in throttling per account name (known or not, so both behave the same): after 5 consecutive
 * failures each new attempt waits 2^(n-5) seconds, up to 15 minutes; at most 100 failures an hour.
 */
export const FREE_FAILURES = 5;
export const MAX_FAILURES_PER_HOUR = 100;
const HOUR = 60 * 60 * 1000;
const MAX_DELAY = 15 * 60 * 1000;

interface ThrottleRow {
  failures: number;
  window_start: number;
  hour_failures: number;
  locked_until: number;
}

/** Milliseconds to wait before this name may try again, or 0. */
export async function throttleWait(db: D1Database, key: string, now = Date.now()): Promise<number> {
  const row = await db.prepare('SELECT failures, window_start, hour_failures, locked_until FROM login_throttle WHERE username_key = ?').bind(key).first<ThrottleRow>();
  if (!row) return 0;
  if (row.hour_failures >= MAX_FAILURES_PER_HOUR && now < row.window_start + HOUR) return row.window_start + HOUR - now;
  return Math.max(0, row.locked_until - now);
}

/** Counts a failure and sets the next delay. */
export async function recordFailure(db: D1Database, key: string, now = Date.now()): Promise<void> {
  const row = await db.prepare('SELECT failures, window_start, hour_failures, locked_until FROM login_throttle WHERE username_key = ?').bind(key).first<ThrottleRow>();
  const fresh = !row || now >= row.window_start + HOUR;
  const failures = (row?.failures ?? 0) + 1;
  const hourFailures = fresh ? 1 : row.hour_failures + 1;
  const windowStart = fresh ? now : row.window_start;
  const delay = failures > FREE_FAILURES ? Math.min(MAX_DELAY, 1000 * 2 ** (failures - FREE_FAILURES - 1)) : 0;
  await db
    .prepare(
      `INSERT INTO login_throttle (username_key, failures, window_start, hour_failures, last_failure_at, locked_until) VALUES (?, ?, ?, ?, ?, ?)
       ON CONFLICT (username_key) DO UPDATE SET failures = excluded.failures, window_start = excluded.window_start,
         hour_failures = excluded.hour_failures, last_failure_at = excluded.last_failure_at, locked_until = excluded.locked_until`,
    )
    .bind(key, failures, windowStart, hourFailures, now, now + delay)
    .run();
}

/** A success clears the consecutive count (the hourly cap stays counted). */
export async function recordSuccess(db: D1Database, key: string): Promise<void> {
  await db.prepare('UPDATE login_throttle SET failures = 0, locked_until = 0 WHERE username_key = ?').bind(key).run();
}
