import type { Hono } from 'hono';
import {
  CreatedUserAnswer,
  CreateUserBody,
  InviteAnswer,
  InviteBody,
  OneTimePasswordAnswer,
  SessionsEndedAnswer,
  UpdateUserBody,
  UserAnswer,
  UsersAnswer,
} from '../../../contracts/api/admin';
import { OkAnswer } from '../../../contracts/api/users';
import type { AppEnv } from '../app-env';
import { newInvite } from '../auth/invites';
import { generatePassword, hashPassword } from '../auth/password';
import { define, type RouteHandler } from '../auth/policy';
import { audit, auditStatement } from '../db/audit';
import { deleteRecoveryCodesStatement } from '../db/recovery-codes';
import { deleteUserSessions, deleteUserSessionsStatement } from '../db/sessions';
import {
  insertUserStatement,
  listUsers,
  publicUser,
  resetTotpStatement,
  setPasswordStatement,
  updateUserStatement,
  userById,
  type UserRow,
} from '../db/users';
import { ApiError } from '../errors';
import { idParam } from '../http/guards';

const ADMIN = { access: 'role', role: 'admin' } as const;

async function mustFind(db: D1Database, id: string): Promise<UserRow> {
  const user = await userById(db, id);
  if (!user) throw new ApiError(404, 'not_found', 'No such user.');
  return user;
}

/** POST /api/admin/users: an account with a one-time password or an invitation, audited. */
const createUser: RouteHandler<typeof CreatedUserAnswer, typeof CreateUserBody> = async (c, { send, readBody }) => {
  const db = c.env.DB;
  const actor = c.var.session.user;
  const body = await readBody();
  // Invited or not, the account starts with a random password; with an invitation nobody is shown it.
  const password = generatePassword();
  const id = crypto.randomUUID();
  const invited = body.delivery === 'invite' ? await newInvite(db, id, 'password', actor.id) : null;
  try {
    await db.batch([
      insertUserStatement(db, {
        id,
        username: body.username,
        name: body.name ?? '',
        email: body.email ?? '',
        phone: body.phone ?? '',
        role: body.role,
        passwordHash: await hashPassword(password, c.env.PASSWORD_PEPPER),
      }),
      ...(invited?.statements ?? []),
      auditStatement(db, {
        actorId: actor.id,
        action: 'user.create',
        target: id,
        outcome: 'ok',
        detail: { username: body.username, role: body.role, delivery: body.delivery },
      }),
    ]);
  } catch (err) {
    if (/UNIQUE/i.test(String(err)))
      throw new ApiError(409, 'username_taken', 'That username is taken.', { username: 'That username is taken.' });
    throw err;
  }
  const user = publicUser((await userById(db, id))!);
  return send(invited ? { user, invite: invited.invite } : { user, oneTimePassword: password }, 201);
};

/** Admin: users, roles, enabling, password resets, second-factor resets and sessions. */
export function adminUserRoutes(app: Hono<AppEnv>): void {
  define(app, 'GET', '/api/admin/users', { policy: ADMIN, answer: UsersAnswer }, async (c, { send }) =>
    send({ users: (await listUsers(c.env.DB)).map(publicUser) }),
  );

  define(app, 'POST', '/api/admin/users', { policy: ADMIN, body: CreateUserBody, answer: CreatedUserAnswer }, createUser);

  define(app, 'GET', '/api/admin/users/:id', { policy: ADMIN, answer: UserAnswer }, async (c, { send }) =>
    send({ user: publicUser(await mustFind(c.env.DB, idParam(c))) }),
  );

  define(
    app,
    'PATCH',
    '/api/admin/users/:id',
    { policy: ADMIN, body: UpdateUserBody, answer: UserAnswer },
    async (c, { send, readBody }) => {
      const db = c.env.DB;
      const actor = c.var.session.user;
      const user = await mustFind(db, idParam(c));
      const body = await readBody();
      if (user.id === actor.id && (body.disabled || (body.role && body.role !== 'admin'))) {
        throw new ApiError(409, 'self_lockout', 'You cannot disable yourself or drop your own admin role.');
      }
      const roleChanged = body.role !== undefined && body.role !== user.role;
      const disabling = body.disabled === true && !user.disabled;
      await db.batch([
        // Only the fields sent: a profile change in flight is not undone, nor is another admin's.
        updateUserStatement(db, user.id, {
          role: body.role,
          disabled: body.disabled,
          name: body.name,
          email: body.email,
          phone: body.phone,
        }),
        // A new role or a disabled account takes effect at once: its sessions end.
        ...(roleChanged || disabling ? [deleteUserSessionsStatement(db, user.id)] : []),
        auditStatement(db, {
          actorId: actor.id,
          action: 'user.update',
          target: user.id,
          outcome: 'ok',
          detail: {
            role: body.role,
            disabled: body.disabled,
            profile: body.name !== undefined || body.email !== undefined || body.phone !== undefined,
          },
        }),
      ]);
      return send({ user: publicUser((await userById(db, user.id))!) });
    },
  );

  define(app, 'POST', '/api/admin/users/:id/password', { policy: ADMIN, answer: OneTimePasswordAnswer }, async (c, { send }) => {
    const db = c.env.DB;
    const user = await mustFind(db, idParam(c));
    const password = generatePassword();
    await db.batch([
      setPasswordStatement(db, user.id, await hashPassword(password, c.env.PASSWORD_PEPPER), true),
      deleteUserSessionsStatement(db, user.id),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'user.password_reset', target: user.id, outcome: 'ok' }),
    ]);
    return send({ oneTimePassword: password });
  });

  define(app, 'POST', '/api/admin/users/:id/totp-reset', { policy: ADMIN, answer: OkAnswer }, async (c, { send }) => {
    const db = c.env.DB;
    const user = await mustFind(db, idParam(c));
    await db.batch([
      resetTotpStatement(db, user.id),
      deleteRecoveryCodesStatement(db, user.id),
      deleteUserSessionsStatement(db, user.id),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'user.totp_reset', target: user.id, outcome: 'ok' }),
    ]);
    return send({ ok: true });
  });

  define(app, 'DELETE', '/api/admin/users/:id/sessions', { policy: ADMIN, answer: SessionsEndedAnswer }, async (c, { send }) => {
    const user = await mustFind(c.env.DB, idParam(c));
    const ended = await deleteUserSessions(c.env.DB, user.id);
    await audit(c.env.DB, {
      actorId: c.var.session.user.id,
      action: 'user.sessions_kill',
      target: user.id,
      outcome: 'ok',
      detail: { ended },
    });
    return send({ ended });
  });

  define(
    app,
    'POST',
    '/api/admin/users/:id/invite',
    { policy: ADMIN, body: InviteBody, answer: InviteAnswer },
    async (c, { send, readBody }) => {
      const db = c.env.DB;
      const user = await mustFind(db, idParam(c));
      const { purpose } = await readBody();
      if (purpose === 'totp' && user.totp_enabled)
        throw new ApiError(409, 'already_enrolled', 'This account has its second factor; reset it first.');
      const { invite, statements } = await newInvite(db, user.id, purpose, c.var.session.user.id);
      await db.batch([
        ...statements,
        auditStatement(db, {
          actorId: c.var.session.user.id,
          action: 'user.invite',
          target: user.id,
          outcome: 'ok',
          detail: { purpose, expiresAt: invite.expiresAt },
        }),
      ]);
      return send({ invite }, 201);
    },
  );
}
