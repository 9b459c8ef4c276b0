import type { Context } from 'hono';
import type { AppEnv } from '../app-env';
import { audit } from '../db/audit';
import { claimStatement, clearStatement, denyAttempt, refundStatement, reportedStatement, type ThrottleBudget } from '../db/throttle';
import { ApiError, invalidRequest } from '../errors';
import { addressGroup } from './address';
import { isKnownDevice } from './known-device';

/**
 * Sign-in throttling. Each attempt is claimed before its password is checked, on three keys: the
 * account name at the client's address (5 consecutive failures free, then each next attempt waits
 * 2^(n-5) s up to 15 minutes, at most 100 an hour), the address alone (20 free, at most 300 an
 * hour: one address spraying many names), and the account from anywhere (10 free, at most 100 an
 * hour, as OWASP ASVS 5.0 asks: many addresses guessing one account). An IPv6 address counts as
 * its /64 (auth/address.ts). The account-wide key is skipped for a browser where the account signed
 * in before (a signed "known device" cookie, auth/known-device.ts), so guessing from elsewhere
 * slows the guesser but cannot lock the owner out of their own browser. Wrong second factors count
 * as failed sign-ins on the same keys. Password changes have a key of their own per user.
 */
export const ACCOUNT_BUDGET: ThrottleBudget = { free: 5, perHour: 100 };
export const ADDRESS_BUDGET: ThrottleBudget = { free: 20, perHour: 300 };
export const ACCOUNT_WIDE_BUDGET: ThrottleBudget = { free: 10, perHour: 100 };
export const PASSWORD_CHANGE_BUDGET: ThrottleBudget = { free: 5, perHour: 30 };

export interface ThrottleKey {
  key: string;
  budget: ThrottleBudget;
}

/** The client's address group as Cloudflare gives the address (clients cannot set it there); 'unknown' where nothing does (local dev). */
export function clientAddress(c: Context<AppEnv>): string {
  return addressGroup(c.req.header('CF-Connecting-IP') ?? 'unknown');
}

/** The key of the address alone, or none without an address (only where Cloudflare is not in front: local dev, tests). */
export function addressKey(c: Context<AppEnv>): ThrottleKey | null {
  const address = clientAddress(c);
  return address === 'unknown' ? null : { key: `addr:${address}`, budget: ADDRESS_BUDGET };
}

export interface SignInKeys {
  account: ThrottleKey;
  address: ThrottleKey | null;
  /** The account from anywhere; null on a known device of the account. */
  accountWide: ThrottleKey | null;
}

/** The keys a sign-in attempt for `username` from this client is claimed on. */
export async function signInKeys(c: Context<AppEnv>, username: string): Promise<SignInKeys> {
  const name = username.toLowerCase();
  return {
    account: { key: `acct:${name}|${clientAddress(c)}`, budget: ACCOUNT_BUDGET },
    address: addressKey(c),
    accountWide: (await isKnownDevice(c, name)) ? null : { key: `acctall:${name}`, budget: ACCOUNT_WIDE_BUDGET },
  };
}

/** The keys of a sign-in, in claim order. */
export const keysOf = (keys: SignInKeys): ThrottleKey[] => [keys.account, keys.address, keys.accountWide].filter((k) => k !== null);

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

/**
 * After a successful sign-in: the account's counts it was claimed on start again (the hourly ones
 * stay), the address gets its claim back. A known device leaves the account-wide count as it was:
 * the owner signing in at home does not give a guesser elsewhere a fresh run of free failures.
 */
export async function signInSucceeded(db: D1Database, keys: SignInKeys): Promise<void> {
  await db.batch([
    clearStatement(db, keys.account.key),
    ...(keys.accountWide ? [clearStatement(db, keys.accountWide.key)] : []),
    ...(keys.address ? [refundStatement(db, keys.address.key)] : []),
  ]);
}

/** An allowed attempt that turned out well on a key whose budget is only for failures: its claim is taken back. */
export async function refundAttempt(db: D1Database, key: ThrottleKey): Promise<void> {
  await refundStatement(db, key.key).run();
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

/** The account's own key for checks of its second factor's codes (recovery-code regeneration, the TOTP enrolment confirm). */
export const codeCheckKey = (userId: string): ThrottleKey => ({ key: `mfa:${userId}`, budget: PASSWORD_CHANGE_BUDGET });

/** A check made under a claim that failed: audited as failed with its reason, then refused with the field's message. */
export async function failedCheck(
  db: D1Database,
  row: { actorId: string; action: string; target: string },
  reason: string,
  fields: Record<string, string>,
): Promise<never> {
  await audit(db, { ...row, outcome: 'failed', detail: { reason } });
  throw invalidRequest(fields);
}
