import type { Hono } from 'hono';
import { z } from 'zod';
import type { AppEnv } from '../app-env';
import { audit } from '../audit';
import { hashPassword, needsRehash, passwordProblem, verifyPassword, MAX_PASSWORD_LENGTH } from '../auth/password';
import { define } from '../auth/policy';
import { clearSessionCookie, createSession, endSession, endUserSessions, loadSession, setSessionCookie } from '../auth/sessions';
import { recordFailure, recordSuccess, throttleWait } from '../auth/throttle';
import { checkTotp, hashRecoveryCode, newRecoveryCodes, newTotpSecret, openSecret, sealSecret } from '../auth/totp';
import { publicUser, userByName, type UserRow } from '../db/users';
import { ApiError } from '../errors';
import { readJson } from '../http/guards';

/**
 * A hash that matches nothing, verified when the user does not exist so that unknown names cost
 * the same PBKDF2 work as wrong passwords (same status, same body, same time).
 */
const DUMMY_HASH = 'pbkdf2-sha256$100000$AAAAAAAAAAAAAAAAAAAAAA$AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA';

const SignIn = z.object({
  username: z.string().trim().min(1).max(64),
  password: z.string().min(1).max(MAX_PASSWORD_LENGTH * 4),
  totp: z.string().trim().max(32).optional(),
});
const ChangePassword = z.object({ current: z.string().min(1).max(MAX_PASSWORD_LENGTH * 4), next: z.string().max(MAX_PASSWORD_LENGTH * 4) });
const TotpConfirm = z.object({ code: z.string().trim().max(16) });

const INVALID = () => new ApiError(401, 'invalid_credentials', 'Wrong username or password.');

/** Checks an admin's second factor: a TOTP code, or an unused recovery code (then spent). */
async function secondFactor(db: D1Database, env: Env, user: UserRow, code: string): Promise<boolean> {
  if (!user.totp_secret) return false;
  if (/^[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}$/i.test(code)) {
    const used = await db
      .prepare('UPDATE recovery_codes SET used_at = ? WHERE user_id = ? AND code_hash = ? AND used_at IS NULL')
      .bind(Date.now(), user.id, await hashRecoveryCode(code))
      .run();
    return (used.meta.changes ?? 0) === 1;
  }
  const step = checkTotp(await openSecret(user.totp_secret, env.TOTP_KEY), code, user.totp_last_step);
  if (step === null) return false;
  const claimed = await db.prepare('UPDATE users SET totp_last_step = ? WHERE id = ? AND totp_last_step < ?').bind(step, user.id, step).run();
  return (claimed.meta.changes ?? 0) === 1;
}

/** Sign-in, sign-out, who am I, password change and TOTP enrolment. */
export function sessionRoutes(app: Hono<AppEnv>): void {
  define(app, 'POST', '/api/session', { access: 'public' }, async (c) => {
    const db = c.env.DB;
    const body = await readJson(c, SignIn);
    const key = body.username.toLowerCase();
    const wait = await throttleWait(db, key);
    if (wait > 0) {
      await audit(db, { actorId: null, action: 'session.signin', target: key.slice(0, 64), outcome: 'denied', detail: { reason: 'throttled' } });
      throw new ApiError(429, 'too_many_attempts', 'Too many failed sign-ins; wait a moment and try again.', undefined, { 'Retry-After': String(Math.ceil(wait / 1000)) });
    }
    const user = await userByName(db, body.username);
    const passwordOk = await verifyPassword(body.password, user?.password_hash ?? DUMMY_HASH, c.env.PASSWORD_PEPPER);
    if (!user || !passwordOk || user.disabled) {
      await recordFailure(db, key);
      const reason = !user ? 'unknown user' : !passwordOk ? 'wrong password' : 'disabled';
      await audit(db, { actorId: user?.id ?? null, action: 'session.signin', target: key.slice(0, 64), outcome: 'failed', detail: { reason } });
      throw INVALID();
    }
    let mfa = false;
    if (user.role === 'admin' && user.totp_enabled) {
      if (!body.totp) throw new ApiError(401, 'totp_required', 'Enter the code from your authenticator app.');
      if (!(await secondFactor(db, c.env, user, body.totp))) {
        await recordFailure(db, key);
        await audit(db, { actorId: user.id, action: 'session.signin', target: key.slice(0, 64), outcome: 'failed', detail: { reason: 'wrong second factor' } });
        throw new ApiError(401, 'invalid_totp', 'That code is not valid; try the current one.');
      }
      mfa = true;
    }
    await recordSuccess(db, key);
    if (needsRehash(user.password_hash)) {
      await db.prepare('UPDATE users SET password_hash = ?, updated_at = ? WHERE id = ?').bind(await hashPassword(body.password, c.env.PASSWORD_PEPPER), Date.now(), user.id).run();
    }
    // A new token at every sign-in; a session the browser still carried ends (no fixation).
    const previous = await loadSession(c);
    if (previous) await endSession(db, previous.tokenHash);
    setSessionCookie(c, await createSession(db, user.id, mfa, c.req.header('User-Agent') ?? ''));
    await audit(db, { actorId: user.id, action: 'session.signin', target: key.slice(0, 64), outcome: 'ok', detail: { mfa } });
    return c.json({ user: publicUser(user), mfa, needsTotpEnrolment: user.role === 'admin' && !user.totp_enabled });
  });

  define(app, 'GET', '/api/session', { access: 'signed-in' }, (c) => {
    const { user, mfa } = c.var.session;
    return c.json({ user: publicUser(user), mfa, needsTotpEnrolment: user.role === 'admin' && !user.totp_enabled });
  });

  define(app, 'DELETE', '/api/session', { access: 'signed-in' }, async (c) => {
    const { tokenHash, user } = c.var.session;
    await endSession(c.env.DB, tokenHash);
    clearSessionCookie(c);
    await audit(c.env.DB, { actorId: user.id, action: 'session.signout', outcome: 'ok' });
    return c.json({ ok: true });
  });

  define(app, 'POST', '/api/session/password', { access: 'signed-in' }, async (c) => {
    const db = c.env.DB;
    const { user, mfa } = c.var.session;
    const body = await readJson(c, ChangePassword);
    if (!(await verifyPassword(body.current, user.password_hash, c.env.PASSWORD_PEPPER))) {
      await audit(db, { actorId: user.id, action: 'user.password_change', target: user.id, outcome: 'failed', detail: { reason: 'wrong current password' } });
      throw new ApiError(400, 'invalid_request', 'Some fields are missing or invalid.', { current: 'This is not your current password.' });
    }
    const problem = passwordProblem(body.next, [user.username]) ?? (body.next === body.current ? 'Choose a password you have not used here.' : null);
    if (problem) throw new ApiError(400, 'invalid_request', 'Some fields are missing or invalid.', { next: problem });
    const hash = await hashPassword(body.next, c.env.PASSWORD_PEPPER);
    await db.prepare('UPDATE users SET password_hash = ?, must_change_password = 0, updated_at = ? WHERE id = ?').bind(hash, Date.now(), user.id).run();
    const ended = await endUserSessions(db, user.id);
    setSessionCookie(c, await createSession(db, user.id, mfa, c.req.header('User-Agent') ?? ''));
    await audit(db, { actorId: user.id, action: 'user.password_change', target: user.id, outcome: 'ok', detail: { sessionsEnded: ended } });
    return c.json({ ok: true });
  });

  define(app, 'POST', '/api/session/totp', { access: 'signed-in' }, async (c) => {
    const { user } = c.var.session;
    if (user.totp_enabled) throw new ApiError(409, 'already_enrolled', 'Two-factor sign-in is already set up; ask an admin to reset it.');
    const { secret, uri } = newTotpSecret(user.username);
    await c.env.DB.prepare('UPDATE users SET totp_secret = ?, totp_last_step = 0, updated_at = ? WHERE id = ?').bind(await sealSecret(secret, c.env.TOTP_KEY), Date.now(), user.id).run();
    await audit(c.env.DB, { actorId: user.id, action: 'user.totp_enrol_start', target: user.id, outcome: 'ok' });
    return c.json({ secret, uri });
  });

  define(app, 'POST', '/api/session/totp/confirm', { access: 'signed-in' }, async (c) => {
    const db = c.env.DB;
    const { user, tokenHash } = c.var.session;
    const { code } = await readJson(c, TotpConfirm);
    if (user.totp_enabled || !user.totp_secret) throw new ApiError(409, 'not_enrolling', 'Start the set-up first.');
    const step = checkTotp(await openSecret(user.totp_secret, c.env.TOTP_KEY), code, 0);
    if (step === null) throw new ApiError(400, 'invalid_request', 'Some fields are missing or invalid.', { code: 'That code is not valid; try the current one.' });
    const { codes, hashes } = await newRecoveryCodes();
    await db.batch([
      db.prepare('UPDATE users SET totp_enabled = 1, totp_last_step = ?, updated_at = ? WHERE id = ?').bind(step, Date.now(), user.id),
      db.prepare('DELETE FROM recovery_codes WHERE user_id = ?').bind(user.id),
      ...hashes.map((h) => db.prepare('INSERT INTO recovery_codes (user_id, code_hash) VALUES (?, ?)').bind(user.id, h)),
      db.prepare('UPDATE sessions SET mfa = 1 WHERE token_hash = ?').bind(tokenHash),
    ]);
    await audit(db, { actorId: user.id, action: 'user.totp_enrolled', target: user.id, outcome: 'ok' });
    return c.json({ recoveryCodes: codes });
  });
}
