/** The sign-in throttle row of one account name (known or not). */
export interface ThrottleRow {
  failures: number;
  window_start: number;
  hour_failures: number;
  locked_until: number;
}

export function throttleRow(db: D1Database, key: string): Promise<ThrottleRow | null> {
  return db.prepare('SELECT failures, window_start, hour_failures, locked_until FROM login_throttle WHERE username_key = ?').bind(key).first<ThrottleRow>();
}

export async function writeThrottle(db: D1Database, key: string, row: ThrottleRow, now: number): Promise<void> {
  await db
    .prepare(
      `INSERT INTO login_throttle (username_key, failures, window_start, hour_failures, last_failure_at, locked_until) VALUES (?, ?, ?, ?, ?, ?)
       ON CONFLICT (username_key) DO UPDATE SET failures = excluded.failures, window_start = excluded.window_start,
         hour_failures = excluded.hour_failures, last_failure_at = excluded.last_failure_at, locked_until = excluded.locked_until`,
    )
    .bind(key, row.failures, row.window_start, row.hour_failures, now, row.locked_until)
    .run();
}

/** A success clears the consecutive count (the hourly cap stays counted). */
export async function clearThrottle(db: D1Database, key: string): Promise<void> {
  await db.prepare('UPDATE login_throttle SET failures = 0, locked_until = 0 WHERE username_key = ?').bind(key).run();
}
