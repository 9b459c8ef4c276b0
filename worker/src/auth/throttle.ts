import { throttleRow, writeThrottle } from '../db/throttle';

/**
 * Sign-in throttling per account name (known or not, so both behave the same): after 5 consecutive
 * failures each new attempt waits 2^(n-5) seconds, up to 15 minutes; at most 100 failures an hour.
 */
export const FREE_FAILURES = 5;
export const MAX_FAILURES_PER_HOUR = 100;
const HOUR = 60 * 60 * 1000;
const MAX_DELAY = 15 * 60 * 1000;

/** Milliseconds to wait before this name may try again, or 0. */
export async function throttleWait(db: D1Database, key: string, now = Date.now()): Promise<number> {
  const row = await throttleRow(db, key);
  if (!row) return 0;
  if (row.hour_failures >= MAX_FAILURES_PER_HOUR && now < row.window_start + HOUR) return row.window_start + HOUR - now;
  return Math.max(0, row.locked_until - now);
}

/** Counts a failure and sets the next delay. */
export async function recordFailure(db: D1Database, key: string, now = Date.now()): Promise<void> {
  const row = await throttleRow(db, key);
  const fresh = !row || now >= row.window_start + HOUR;
  const failures = (row?.failures ?? 0) + 1;
  const delay = failures > FREE_FAILURES ? Math.min(MAX_DELAY, 1000 * 2 ** (failures - FREE_FAILURES - 1)) : 0;
  await writeThrottle(db, key, { failures, window_start: fresh ? now : row.window_start, hour_failures: fresh ? 1 : row.hour_failures + 1, locked_until: now + delay }, now);
}
