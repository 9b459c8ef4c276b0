import type { Context } from 'hono';
import { WRITE_BUDGETS } from '../../../contracts/api/budgets';
import type { AppEnv } from '../app-env';
import { audit, type AuditEvent } from '../db/audit';
import { claimStatement, countUse, takeEndedWindows, windowEnd } from '../db/rate-windows';
import { ApiError } from '../errors';

/**
 * Denied requests are audited in aggregate, as throttled sign-ins are: per account and action, the
 * first denial of a ten-minute window writes its row (with its target), the rest of the window
 * only count, and the count is reported in one row (by the next window's first denial, or by the
 * hourly housekeeping). A signed-in user looping a forbidden route writes a few rows an hour, not one each.
 */
export const DENIAL_WINDOW_MS = 10 * 60 * 1000;
const DENIAL_PREFIX = 'deny:';

/** Audits a denial in aggregate (see DENIAL_WINDOW_MS). */
export async function auditDenial(
  db: D1Database,
  event: Omit<AuditEvent, 'outcome'> & { actorId: string },
  now = Date.now(),
): Promise<void> {
  const use = await countUse(db, `${DENIAL_PREFIX}${event.actorId}|${event.action}`, DENIAL_WINDOW_MS, now);
  if (use.count !== 1) return;
  const repeated = use.carry > 1 ? { repeatedBefore: use.carry - 1 } : {};
  await audit(db, { ...event, outcome: 'denied', detail: { ...event.detail, ...repeated } });
}

/** The housekeeping's part: each ended window's denials that were only counted, in one row each. */
export async function reportDenials(db: D1Database, now = Date.now()): Promise<number> {
  const ended = await takeEndedWindows(db, DENIAL_PREFIX, DENIAL_WINDOW_MS, now);
  let reported = 0;
  for (const window of ended.filter((w) => w.count > 1)) {
    const [actorId, action] = window.key.slice(DENIAL_PREFIX.length).split('|') as [string, string];
    await audit(db, { actorId, action, outcome: 'denied', detail: { repeated: window.count - 1, since: window.windowStart } });
    reported++;
  }
  return reported;
}

export type WriteKind = keyof typeof WRITE_BUDGETS;

/** Spends one write of this kind from the signed-in user's budget, or refuses it with 429 and Retry-After. */
export async function spendWrite(c: Context<AppEnv>, kind: WriteKind, now = Date.now()): Promise<void> {
  if (await writeClaimStatement(c, kind, now).first()) return;
  await refuseWrite(c, kind, now);
}

/**
 * spendWrite as the first statement of the write's own batch (saving a call to D1): the batch's
 * writes after it check `changes() = 1`; when its result has no row, the batch wrote nothing and
 * the caller answers with refuseWrite.
 */
export function writeClaimStatement(c: Context<AppEnv>, kind: WriteKind, now: number): D1PreparedStatement {
  return claimStatement(c.env.DB, writeKey(c, kind), WRITE_BUDGETS[kind], now);
}

const writeKey = (c: Context<AppEnv>, kind: WriteKind) => `write:${kind}:${c.var.session.user.id}`;

/** The refusal of a write whose budget is spent: audited in aggregate, thrown as 429 with Retry-After. */
export async function refuseWrite(c: Context<AppEnv>, kind: WriteKind, now: number): Promise<never> {
  const { user } = c.var.session;
  const retryAt = await windowEnd(c.env.DB, writeKey(c, kind), WRITE_BUDGETS[kind], now);
  await auditDenial(
    c.env.DB,
    { actorId: user.id, action: `${kind}.write`, target: user.id, detail: { reason: 'write budget spent' } },
    now,
  );
  throw new ApiError(
    429,
    'too_many_writes',
    `You have made too many changes of ${kind} in the last hour; wait a while and try again.`,
    undefined,
    {
      'Retry-After': String(Math.max(1, Math.ceil((retryAt - now) / 1000))),
    },
  );
}
