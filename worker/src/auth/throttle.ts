import type { Context } from 'hono';
import type { AppEnv } from '../app-env';
import { audit } from '../db/audit';
import { claimStatement, clearStatement, denyAttempt, refundStatement, reportedStatement, type ThrottleBudget } from '../db/throttle';
import { ApiError } from '../errors';

/**
 * Sign-in throttling. Each attempt is claimed before its password is checked, on two keys: the
 * account name at the client's address (5 consecutive failures free, then each next attempt waits
 * 2^(n-5) s up to 15 minutes, at most 100 an hour) and the address alone (20 free, at most 300 an
 * hour: one address spraying many names). An outsider elsewhere can therefore not lock out a user,
 * and parallel guesses are counted one by one. Password changes have a key of their own per user.
 */
export const ACCOUNT_BUDGET: ThrottleBudget = { free: 5, perHour: 100 };
export const ADDRESS_BUDGET: ThrottleBudget = { free: 20, perHour: 300 };
export const PASSWORD_CHANGE_BUDGET: ThrottleBudget = { free: 5, perHour: 30 };

export interface ThrottleKey {
  key: string;
  budget: ThrottleBudget;
}

/** The client's address as Cloudflare gives it (clients cannot set it there); 'unknown' where nothing does (local dev). */
export function clientAddress(c: Context<AppEnv>): string {
  return (c.req.header('CF-Connecting-IP') ?? 'unknown').slice(0, 64);
}

/**
 * The keys a sign-in attempt for `username` from this client is claimed on. Without an address
 * (only where Cloudflare is not in front: local dev, tests) there is no address budget to keep.
 */
export function signInKeys(c: Context<AppEnv>, username: string): { account: ThrottleKey; address: ThrottleKey | null } {
  const address = clientAddress(c);
  return {
    account: { key: `acct:${username.toLowerCase()}|${address}`, budget: ACCOUNT_BUDGET },
    address: address === 'unknown' ? null : { key: `addr:${address}`, budget: ADDRESS_BUDGET },
  };
}

/** The keys of a sign-in, in claim order. */
export const keysOf = (keys: ReturnType<typeof signInKeys>): ThrottleKey[] =>
  keys.address ? [keys.account, keys.address] : [keys.account];

export type Claim = { ok: true; deniedBefore: number } | { ok: false; waitMs: number; first: boolean };

/**
 * Claims an attempt on every key at once (one batch: a transaction). Refused when any key must
 * wait; then `first` says whether this is the first refusal since the last allowed attempt (the
 * one that gets an audit row). Allowed: `deniedBefore` is how many were refused since the last
 * allowed attempt (reported in one audit row, then taken off the tally).
 */
export async function claimAttempt(db: D1Database, keys: ThrottleKey[], now = Date.now()): Promise<Claim> {
  const results = await db.batch<{ failures: number; denied: number }>(keys.map(({ key, budget }) => claimStatement(db, key, budget, now)));
  const rows = results.map((r) => r.results[0]);
  const refused = keys.filter((_, i) => !rows[i]);
  if (refused.length) {
    // The keys that let it through take their count back: a refused attempt counts only as refused.
    const allowed = keys.filter((_, i) => rows[i]);
    if (allowed.length) await db.batch(allowed.map(({ key }) => refundStatement(db, key)));
    const denials = await Promise.all(refused.map(({ key, budget }) => denyAttempt(db, key, budget, now)));
    return { ok: false, waitMs: Math.max(...denials.map((d) => d.waitMs)), first: denials.some((d) => d.first) };
  }
  const deniedBefore = Math.max(0, ...rows.map((r) => r!.denied));
  const reported = keys.flatMap(({ key }, i) => (rows[i]!.denied > 0 ? [reportedStatement(db, key, rows[i]!.denied)] : []));
  if (reported.length) await db.batch(reported);
  return { ok: true, deniedBefore };
}

/** After a successful sign-in: the account's count starts again, the address gets its claim back. */
export async function signInSucceeded(db: D1Database, keys: ReturnType<typeof signInKeys>): Promise<void> {
  await db.batch([clearStatement(db, keys.account.key), ...(keys.address ? [refundStatement(db, keys.address.key)] : [])]);
}

/** After a successful password check on another key (a password change): its count starts again. */
export async function attemptSucceeded(db: D1Database, key: ThrottleKey): Promise<void> {
  await clearStatement(db, key.key).run();
}

/**
 * Claims an attempt on the keys, or refuses it with 429 and Retry-After. The audit rows are
 * aggregated: one when attempts are first refused, one with the count when they are allowed again;
 * the refusals between write nothing (no flooding the log for free). No keys: nothing to claim.
 */
export async function claimOrRefuse(
  db: D1Database,
  keys: ThrottleKey[],
  row: { actorId: string | null; action: string; target: string },
  what: string,
): Promise<void> {
  if (!keys.length) return;
  const claim = await claimAttempt(db, keys);
  if (!claim.ok && claim.first) await audit(db, { ...row, outcome: 'denied', detail: { reason: 'throttled' } });
  if (claim.ok && claim.deniedBefore > 0)
    await audit(db, { ...row, outcome: 'denied', detail: { reason: 'throttled', attempts: claim.deniedBefore } });
  if (!claim.ok)
    throw new ApiError(429, 'too_many_attempts', `Too many failed ${what}; wait a moment and try again.`, undefined, {
      'Retry-After': String(Math.ceil(claim.waitMs / 1000)),
    });
}
