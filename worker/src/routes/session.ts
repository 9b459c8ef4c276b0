import type { Hono } from 'hono';
import {
  AcceptInviteBody,
  ChangePasswordBody,
  RecoveryCodesAnswer,
  SessionAnswer,
  SignInBody,
  TotpConfirmBody,
  TotpStartAnswer,
  TotpStartBody,
} from '../../../contracts/api/session';
import { OkAnswer } from '../../../contracts/api/users';
import type { AppEnv } from '../app-env';
import { hashPassword, needsRehash, passwordProblem, verifyPassword } from '../auth/password';
import { define, type RouteHandler } from '../auth/policy';
import { auditDenial } from '../auth/budgets';
import { rememberDevice } from '../auth/known-device';
import { clearSessionCookie, createSession, loadSession, setSessionCookie } from '../auth/sessions';
import { secondFactor } from '../auth/second-factor';
import {
  addressKey,
  attemptSucceeded,
  claimOrRefuse,
  clientAddress,
  codeCheckKey,
  failedCheck,
  keysOf,
  PASSWORD_CHANGE_BUDGET,
  refundAttempt,
  signInKeys,
  signInSucceeded,
} from '../auth/throttle';
import { checkTotp, hashOneTimeCode, newRecoveryCodes, newTotpSecret, openSecret, sealSecret } from '../auth/totp';
import { audit } from '../db/audit';
import { acceptPasswordInviteStatements, confirmTotpStatements, hasLiveInvite, inviteOwner } from '../db/invites';
import { deleteSession, deleteUserSessions } from '../db/sessions';
import { publicUser, rehashPassword, setPasswordStatement, setTotpSecret, userById, userByName, type UserRow } from '../db/users';
import { ApiError, invalidRequest } from '../errors';

/**
 * A hash that matches nothing, verified when the user does not exist so that unknown names cost
 * the same PBKDF2 work as wrong passwords (same status, same body, same time).
 */
const DUMMY_HASH = 'pbkdf2-sha256$100000$AAAAAAAAAAAAAAAAAAAAAA$AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA';

const INVALID = () => new ApiError(401, 'invalid_credentials', 'Wrong username or password.');

const sessionInfo = (user: UserRow, mfa: boolean) => ({
  user: publicUser(user),
  mfa,
  needsTotpEnrolment: user.role === 'admin' && !user.totp_enabled,
});

/** POST /api/session: the password (and an admin's second factor) checked under the throttle's claim, then a fresh session. */
const signIn: RouteHandler<typeof SessionAnswer, typeof SignInBody> = async (c, { send, readBody }) => {
  const db = c.env.DB;
  const body = await readBody();
  const key = body.username.toLowerCase();
  // The attempt is counted before the password is checked (one statement per key), so guesses
  // sent in parallel are throttled one by one.
  const keys = await signInKeys(c, key);
  await claimOrRefuse(db, keysOf(keys), { actorId: null, action: 'session.signin', target: key.slice(0, 64) }, 'sign-ins');
  const user = await userByName(db, body.username);
  const passwordOk = await verifyPassword(body.password, user?.password_hash ?? DUMMY_HASH, c.env.PASSWORD_PEPPER);
  if (!user || !passwordOk || user.disabled) {
    const reason = !user ? 'unknown user' : !passwordOk ? 'wrong password' : 'disabled';
    await audit(db, {
      actorId: user?.id ?? null,
      action: 'session.signin',
      target: key.slice(0, 64),
      outcome: 'failed',
      detail: { reason },
    });
    throw INVALID();
  }
  let mfa = false;
  if (user.role === 'admin' && user.totp_enabled) {
    if (!body.totp) throw new ApiError(401, 'totp_required', 'Enter the code from your authenticator app.');
    if (!(await secondFactor(db, c.env, user, body.totp))) {
      await audit(db, {
        actorId: user.id,
        action: 'session.signin',
        target: key.slice(0, 64),
        outcome: 'failed',
        detail: { reason: 'wrong second factor' },
      });
      throw new ApiError(401, 'invalid_totp', 'That code is not valid; try the current one.');
    }
    mfa = true;
  }
  await signInSucceeded(db, keys);
  if (needsRehash(user.password_hash)) await rehashPassword(db, user.id, await hashPassword(body.password, c.env.PASSWORD_PEPPER));
  // A new token at every sign-in; a session the browser still carried ends (no fixation).
  const previous = await loadSession(c);
  if (previous) await deleteSession(db, previous.tokenHash);
  setSessionCookie(c, await createSession(db, user.id, mfa, c.req.header('User-Agent') ?? ''));
  await rememberDevice(c, key);
  await audit(db, { actorId: user.id, action: 'session.signin', target: key.slice(0, 64), outcome: 'ok', detail: { mfa } });
  return send(sessionInfo(user, mfa));
};

/** POST /api/session/password: the current password checked under the account's own throttle, every other session ended. */
const changePassword: RouteHandler<typeof OkAnswer, typeof ChangePasswordBody> = async (c, { send, readBody }) => {
  const db = c.env.DB;
  const { user, mfa } = c.var.session;
  const body = await readBody();
  // Throttled like sign-in, on a key of the account's own: a stolen session cannot guess the password.
  const key = { key: `pw:${user.id}`, budget: PASSWORD_CHANGE_BUDGET };
  const row = { actorId: user.id, action: 'user.password_change', target: user.id };
  await claimOrRefuse(db, [key], row, 'password checks');
  if (!(await verifyPassword(body.current, user.password_hash, c.env.PASSWORD_PEPPER)))
    return failedCheck(db, row, 'wrong current password', { current: 'This is not your current password.' });
  const problem =
    passwordProblem(body.next, [user.username]) ?? (body.next === body.current ? 'Choose a password you have not used here.' : null);
  await attemptSucceeded(db, key);
  if (problem) throw invalidRequest({ next: problem });
  await setPasswordStatement(db, user.id, await hashPassword(body.next, c.env.PASSWORD_PEPPER), false).run();
  const ended = await deleteUserSessions(db, user.id);
  setSessionCookie(c, await createSession(db, user.id, mfa, c.req.header('User-Agent') ?? ''));
  await audit(db, {
    actorId: user.id,
    action: 'user.password_change',
    target: user.id,
    outcome: 'ok',
    detail: { sessionsEnded: ended },
  });
  return send({ ok: true });
};

/** POST /api/invites/accept: an invitation's one-time code spent once, setting the password it was made for. */
const acceptInvite: RouteHandler<typeof SessionAnswer, typeof AcceptInviteBody> = async (c, { send, readBody }) => {
  const db = c.env.DB;
  const body = await readBody();
  // Codes carry 128 bits, so guessing is hopeless; the address budget still caps the work a sender can cause.
  const address = addressKey(c);
  const keys = address ? [address] : [];
  await claimOrRefuse(db, keys, { actorId: null, action: 'invite.accept', target: clientAddress(c) }, 'invitation codes');
  const codeHash = await hashOneTimeCode(body.code);
  const ownerId = await inviteOwner(db, codeHash, 'password');
  const user = ownerId ? await userById(db, ownerId) : null;
  if (!user || user.disabled) {
    await audit(db, {
      actorId: null,
      action: 'invite.accept',
      target: user?.id ?? '',
      outcome: 'failed',
      detail: { reason: user ? 'disabled' : 'unknown or expired code' },
    });
    throw invalidRequest({
      code: 'This invitation is not valid or has expired; ask an admin for a new one.',
    });
  }
  const problem = passwordProblem(body.password, [user.username]);
  if (problem) throw invalidRequest({ password: problem });
  const hash = await hashPassword(body.password, c.env.PASSWORD_PEPPER);
  // Set and spent in one batch, only while the invitation is live: a double submit sets it once.
  const results = await db.batch<{ user_id: string }>(
    acceptPasswordInviteStatements(db, { codeHash, userId: user.id, passwordHash: hash }),
  );
  if (!results.at(-1)?.results.length)
    throw new ApiError(409, 'already_used', 'This invitation was used already; sign in with the password you chose.');
  // Only failures use the address's budget: this claim is taken back, as a sign-in's is.
  if (address) await refundAttempt(db, address);
  setSessionCookie(c, await createSession(db, user.id, false, c.req.header('User-Agent') ?? ''));
  await audit(db, { actorId: user.id, action: 'invite.accept', target: user.id, outcome: 'ok' });
  const fresh = (await userById(db, user.id))!;
  return send(sessionInfo(fresh, false));
};

/**
 * POST /api/session/totp/confirm: the first code of the new authenticator, checked under the
 * account's own throttle (claimed before the check, as every code check is) and only while the
 * enrolment code is live; then, once, the second factor on and the recovery codes shown.
 */
const confirmTotp: RouteHandler<typeof RecoveryCodesAnswer, typeof TotpConfirmBody> = async (c, { send, readBody }) => {
  const db = c.env.DB;
  const { user, tokenHash } = c.var.session;
  const { code } = await readBody();
  if (user.totp_enabled || !user.totp_secret) throw new ApiError(409, 'not_enrolling', 'Start the set-up first.');
  const key = codeCheckKey(user.id);
  const row = { actorId: user.id, action: 'user.totp_enrolled', target: user.id };
  await claimOrRefuse(db, [key], row, 'code checks');
  if (!(await hasLiveInvite(db, user.id, 'totp'))) throw ENROLMENT_EXPIRED();
  const step = checkTotp(await openSecret(user.totp_secret, c.env.TOTP_KEY), code, 0);
  if (step === null) return failedCheck(db, row, 'wrong code', { code: 'That code is not valid; try the current one.' });
  await attemptSucceeded(db, key);
  const { codes, hashes } = await newRecoveryCodes();
  const confirm = confirmTotpStatements(db, { userId: user.id, step, hashes, tokenHash });
  const results = await db.batch(confirm.statements);
  if ((results[confirm.enabled]?.meta.changes ?? 0) !== 1)
    throw new ApiError(409, 'already_enrolled', 'Two-factor sign-in was set up already; use the codes shown then.');
  await audit(db, { actorId: user.id, action: 'user.totp_enrolled', target: user.id, outcome: 'ok' });
  return send({ recoveryCodes: codes });
};

const ENROLMENT_EXPIRED = () =>
  new ApiError(409, 'enrolment_expired', 'Your enrolment code has expired or was used; ask an admin for a new one.');

/** Sign-in, sign-out, who am I, password change and TOTP enrolment. */
export function sessionRoutes(app: Hono<AppEnv>): void {
  define(app, 'POST', '/api/session', { policy: { access: 'public' }, body: SignInBody, answer: SessionAnswer }, signIn);

  define(app, 'GET', '/api/session', { policy: { access: 'signed-in' }, answer: SessionAnswer }, (c, { send }) =>
    send(sessionInfo(c.var.session.user, c.var.session.mfa)),
  );

  define(app, 'DELETE', '/api/session', { policy: { access: 'signed-in' }, answer: OkAnswer }, async (c, { send }) => {
    const { tokenHash, user } = c.var.session;
    await deleteSession(c.env.DB, tokenHash);
    clearSessionCookie(c);
    await audit(c.env.DB, { actorId: user.id, action: 'session.signout', outcome: 'ok' });
    return send({ ok: true });
  });

  define(
    app,
    'POST',
    '/api/session/password',
    { policy: { access: 'signed-in' }, body: ChangePasswordBody, answer: OkAnswer },
    changePassword,
  );

  define(
    app,
    'POST',
    '/api/session/totp',
    { policy: { access: 'signed-in' }, body: TotpStartBody, answer: TotpStartAnswer },
    async (c, { send, readBody }) => {
      const db = c.env.DB;
      const { user } = c.var.session;
      if (user.totp_enabled) throw new ApiError(409, 'already_enrolled', 'Two-factor sign-in is already set up; ask an admin to reset it.');
      // Only with an enrolment code an admin or the CLI made for this account (kept until confirmed).
      const { invite } = await readBody();
      if ((await inviteOwner(db, await hashOneTimeCode(invite), 'totp')) !== user.id) {
        await auditDenial(db, {
          actorId: user.id,
          action: 'user.totp_enrol_start',
          target: user.id,
          detail: { reason: 'no valid enrolment code' },
        });
        throw invalidRequest({
          invite: 'This enrolment code is not valid for your account, or it has expired; ask an admin for a new one.',
        });
      }
      const { secret, uri } = newTotpSecret(user.username);
      await setTotpSecret(db, user.id, await sealSecret(secret, c.env.TOTP_KEY));
      await audit(db, { actorId: user.id, action: 'user.totp_enrol_start', target: user.id, outcome: 'ok' });
      return send({ secret, uri });
    },
  );

  define(
    app,
    'POST',
    '/api/session/totp/confirm',
    { policy: { access: 'signed-in' }, body: TotpConfirmBody, answer: RecoveryCodesAnswer },
    confirmTotp,
  );

  define(app, 'POST', '/api/invites/accept', { policy: { access: 'public' }, body: AcceptInviteBody, answer: SessionAnswer }, acceptInvite);
}
