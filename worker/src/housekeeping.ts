// The Worker's hourly housekeeping (wrangler.toml `crons`): what has expired goes, with any R2
// objects it held. A local Worker runs no crons: `npm run admin -- uploads prune` does the uploads' part by hand.
import { reportDenials } from './auth/budgets';
import { pruneInvites } from './db/invites';
import { pruneRateWindows } from './db/rate-windows';
import { pruneSessions } from './db/sessions';
import { pruneThrottle } from './db/throttle';
import { deleteUploadStatement, expiredUploads, pruneCompletedUploads, uploadKeys } from './db/uploads';

/** Removes unfinished uploads past their expiry, with every object they stored; old completed rows go too. */
export async function pruneUploads(env: Env, now = Date.now()): Promise<number> {
  const expired = await expiredUploads(env.DB, now);
  for (const upload of expired) {
    await env.MONTAGES.delete(await uploadKeys(env.DB, upload));
    await deleteUploadStatement(env.DB, upload.id).run();
  }
  await pruneCompletedUploads(env.DB, now);
  return expired.length;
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
