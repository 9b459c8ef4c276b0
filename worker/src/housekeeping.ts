// The Worker's hourly housekeeping (wrangler.toml `crons`): what has expired goes, with any R2
// objects it held. A local Worker runs no crons: `npm run admin -- uploads prune` does the uploads' part by hand.
import { reportDenials } from './auth/budgets';
import { pruneInvites } from './db/invites';
import { pruneRateWindows } from './db/rate-windows';
import { deleteFolder } from './r2-objects';
import { pruneSessions } from './db/sessions';
import { pruneThrottle } from './db/throttle';
import { deleteUploadStatement, expiredUploads, pruneCompletedUploads } from './db/uploads';

/**
 * Removes unfinished uploads past their expiry, with every object they stored (R2 first, then the
 * row, so a failure leaves the row to try again); one upload that fails does not stop the others.
 * Returns how many were removed.
 */
export async function pruneUploads(env: Env, now = Date.now()): Promise<number> {
  let removed = 0;
  for (const upload of await expiredUploads(env.DB, now)) {
    try {
      await deleteFolder(env.MONTAGES, upload.object_prefix);
      await deleteUploadStatement(env.DB, upload.id).run();
      removed++;
    } catch (err) {
      console.error(`housekeeping: upload ${upload.id} not pruned this time`, err);
    }
  }
  await pruneCompletedUploads(env.DB, now);
  return removed;
}

/** Throttle rows untouched for a day, ended sessions, expired invitations, abandoned uploads (with their objects), and ended windows of denials and write budgets. */
export async function housekeep(env: Env, now = Date.now()): Promise<void> {
  await pruneThrottle(env.DB, now);
  await pruneSessions(env.DB, now);
  await pruneInvites(env.DB, now);
  await pruneUploads(env, now);
  await reportDenials(env.DB, now);
  await pruneRateWindows(env.DB, now);
}
