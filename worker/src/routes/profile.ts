import type { Hono } from 'hono';
import { SessionsEndedAnswer, UserAnswer } from '../../../contracts/api/admin';
import { ProfileBody, ProfileSessionsAnswer, RecoveryCodesAnswer, RegenerateCodesBody } from '../../../contracts/api/session';
import type { AppEnv } from '../app-env';
import { define } from '../auth/policy';
import { totpCodeOk } from '../auth/second-factor';
import { attemptSucceeded, claimOrRefuse, codeCheckKey, failedCheck } from '../auth/throttle';
import { newRecoveryCodes } from '../auth/totp';
import { audit, auditIfChangedStatement, auditStatement } from '../db/audit';
import { replaceRecoveryCodesStatements } from '../db/recovery-codes';
import { deleteOtherSessions, sessionsOf } from '../db/sessions';
import { publicUser, updateUserStatement, userById } from '../db/users';
import { ApiError } from '../errors';

/** Any user past the first sign-in (admins with their second factor): their own account. */
const SELF = { access: 'role', role: 'viewer' } as const;

/** The profile page: one's own name, email and phone, sessions, and recovery codes. */
export function profileRoutes(app: Hono<AppEnv>): void {
  define(app, 'PATCH', '/api/profile', { policy: SELF, body: ProfileBody, answer: UserAnswer }, async (c, { send, readBody }) => {
    const db = c.env.DB;
    const { user } = c.var.session;
    const body = await readBody();
    // Only the columns the profile owns, and only while the account is enabled: a request that was
    // in flight when an admin disabled it writes nothing (and never writes back `disabled` or `role`).
    const [written] = await db.batch([
      updateUserStatement(db, user.id, { name: body.name, email: body.email, phone: body.phone }, { enabledOnly: true }),
      auditIfChangedStatement(db, {
        actorId: user.id,
        action: 'user.profile',
        target: user.id,
        outcome: 'ok',
        detail: { fields: Object.keys(body).filter((k) => body[k as keyof typeof body] !== undefined) },
      }),
    ]);
    if (!written?.results.length) throw new ApiError(401, 'unauthenticated', 'Sign in first.');
    return send({ user: publicUser((await userById(db, user.id))!) });
  });

  define(app, 'GET', '/api/profile/sessions', { policy: SELF, answer: ProfileSessionsAnswer }, async (c, { send }) => {
    const { user, tokenHash } = c.var.session;
    const rows = await sessionsOf(c.env.DB, user.id, Date.now());
    return send({
      sessions: rows.map((r) => ({
        createdAt: r.created_at,
        lastSeenAt: r.last_seen_at,
        userAgent: r.user_agent,
        current: r.token_hash === tokenHash,
      })),
    });
  });

  define(app, 'DELETE', '/api/profile/sessions', { policy: SELF, answer: SessionsEndedAnswer }, async (c, { send }) => {
    const { user, tokenHash } = c.var.session;
    const ended = await deleteOtherSessions(c.env.DB, user.id, tokenHash);
    await audit(c.env.DB, {
      actorId: user.id,
      action: 'user.sessions_kill',
      target: user.id,
      outcome: 'ok',
      detail: { ended, others: true },
    });
    return send({ ended });
  });

  define(
    app,
    'POST',
    '/api/profile/recovery-codes',
    { policy: SELF, body: RegenerateCodesBody, answer: RecoveryCodesAnswer },
    async (c, { send, readBody }) => {
      const db = c.env.DB;
      const { user } = c.var.session;
      const { code } = await readBody();
      if (!user.totp_enabled || !user.totp_secret) throw new ApiError(409, 'not_enrolled', 'Set up two-factor sign-in first.');
      // Throttled on the account's own key, like a password check: a stolen session cannot guess codes.
      const key = codeCheckKey(user.id);
      const row = { actorId: user.id, action: 'user.recovery_codes', target: user.id };
      await claimOrRefuse(db, [key], row, 'code checks');
      if (!(await totpCodeOk(db, c.env, user, code)))
        return failedCheck(db, row, 'wrong code', { code: 'That code is not valid; try the current one.' });
      await attemptSucceeded(db, key);
      const { codes, hashes } = await newRecoveryCodes();
      await db.batch([
        ...replaceRecoveryCodesStatements(db, user.id, hashes),
        auditStatement(db, { actorId: user.id, action: 'user.recovery_codes', target: user.id, outcome: 'ok' }),
      ]);
      return send({ recoveryCodes: codes });
    },
  );
}
