import { spendRecoveryCode } from '../db/recovery-codes';
import { claimTotpStep, type UserRow } from '../db/users';
import { checkTotp, hashOneTimeCode, openSecret, RECOVERY_CODE } from './totp';

/** A current TOTP code of the user's app, claimed so that it works once. */
export async function totpCodeOk(db: D1Database, env: Env, user: UserRow, code: string): Promise<boolean> {
  if (!user.totp_secret) return false;
  const step = checkTotp(await openSecret(user.totp_secret, env.TOTP_KEY), code, user.totp_last_step);
  return step !== null && (await claimTotpStep(db, user.id, step));
}

/** An admin's second factor at sign-in: a TOTP code, or an unused recovery code (then spent). */
export async function secondFactor(db: D1Database, env: Env, user: UserRow, code: string): Promise<boolean> {
  if (!user.totp_secret) return false;
  if (RECOVERY_CODE.test(code)) return spendRecoveryCode(db, user.id, await hashOneTimeCode(code));
  return totpCodeOk(db, env, user, code);
}
