import type { Hono } from 'hono';
import { z } from 'zod';
import type { AppEnv } from '../app-env';
import { audit, auditStatement } from '../audit';
import { generatePassword, hashPassword } from '../auth/password';
import { define } from '../auth/policy';
import { ROLES } from '../auth/roles';
import { endUserSessions, endUserSessionsStatement } from '../auth/sessions';
import { publicUser, userById, type UserRow } from '../db/users';
import { ApiError } from '../errors';
import { idParam, readJson } from '../http/guards';

const ADMIN = { access: 'role', role: 'admin' } as const;
const Profile = {
  name: z.string().trim().max(200).optional(),
  email: z.union([z.literal(''), z.email().max(254)]).optional(),
  phone: z.string().trim().max(40).regex(/^[0-9+()./ -]*$/, 'Digits, spaces and + ( ) . / - only.').optional(),
};
const CreateUser = z.object({ username: z.string().trim().regex(/^[A-Za-z0-9._-]{3,64}$/, '3 to 64 letters, digits, dots, dashes or underscores.'), role: z.enum(ROLES), ...Profile });
const UpdateUser = z.object({ role: z.enum(ROLES).optional(), disabled: z.boolean().optional(), ...Profile });

async function mustFind(db: D1Database, id: string): Promise<UserRow> {
  const user = await userById(db, id);
  if (!user) throw new ApiError(404, 'not_found', 'No such user.');
  return user;
}

/** Admin: users, roles, enabling, password resets, second-factor resets and sessions. */
export function adminUserRoutes(app: Hono<AppEnv>): void {
  define(app, 'GET', '/api/admin/users', ADMIN, async (c) => {
    const { results } = await c.env.DB.prepare('SELECT * FROM users ORDER BY username').all<UserRow>();
    return c.json({ users: results.map(publicUser) });
  });

  define(app, 'POST', '/api/admin/users', ADMIN, async (c) => {
    const db = c.env.DB;
    const actor = c.var.session.user;
    const body = await readJson(c, CreateUser);
    const password = generatePassword();
    const id = crypto.randomUUID();
    const now = Date.now();
    try {
      await db.batch([
        db
          .prepare('INSERT INTO users (id, username, display_name, email, phone, role, password_hash, must_change_password, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, 1, ?, ?)')
          .bind(id, body.username, body.name ?? '', body.email ?? '', body.phone ?? '', body.role, await hashPassword(password, c.env.PASSWORD_PEPPER), now, now),
        auditStatement(db, { actorId: actor.id, action: 'user.create', target: id, outcome: 'ok', detail: { username: body.username, role: body.role } }),
      ]);
    } catch (err) {
      if (/UNIQUE/i.test(String(err))) throw new ApiError(409, 'username_taken', 'That username is taken.', { username: 'That username is taken.' });
      throw err;
    }
    return c.json({ user: publicUser((await userById(db, id))!), oneTimePassword: password }, 201);
  });

  define(app, 'GET', '/api/admin/users/:id', ADMIN, async (c) => c.json({ user: publicUser(await mustFind(c.env.DB, idParam(c))) }));

  define(app, 'PATCH', '/api/admin/users/:id', ADMIN, async (c) => {
    const db = c.env.DB;
    const actor = c.var.session.user;
    const user = await mustFind(db, idParam(c));
    const body = await readJson(c, UpdateUser);
    if (user.id === actor.id && (body.disabled || (body.role && body.role !== 'admin'))) {
      throw new ApiError(409, 'self_lockout', 'You cannot disable yourself or drop your own admin role.');
    }
    const roleChanged = body.role !== undefined && body.role !== user.role;
    const disabling = body.disabled === true && !user.disabled;
    await db.batch([
      db
        .prepare('UPDATE users SET role = ?, disabled = ?, display_name = ?, email = ?, phone = ?, updated_at = ? WHERE id = ?')
        .bind(body.role ?? user.role, body.disabled === undefined ? user.disabled : body.disabled ? 1 : 0, body.name ?? user.display_name, body.email ?? user.email, body.phone ?? user.phone, Date.now(), user.id),
      // A new role or a disabled account takes effect at once: its sessions end.
      ...(roleChanged || disabling ? [endUserSessionsStatement(db, user.id)] : []),
      auditStatement(db, { actorId: actor.id, action: 'user.update', target: user.id, outcome: 'ok', detail: { role: body.role, disabled: body.disabled, profile: body.name !== undefined || body.email !== undefined || body.phone !== undefined } }),
    ]);
    return c.json({ user: publicUser((await userById(db, user.id))!) });
  });

  define(app, 'POST', '/api/admin/users/:id/password', ADMIN, async (c) => {
    const db = c.env.DB;
    const user = await mustFind(db, idParam(c));
    const password = generatePassword();
    await db.batch([
      db.prepare('UPDATE users SET password_hash = ?, must_change_password = 1, updated_at = ? WHERE id = ?').bind(await hashPassword(password, c.env.PASSWORD_PEPPER), Date.now(), user.id),
      endUserSessionsStatement(db, user.id),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'user.password_reset', target: user.id, outcome: 'ok' }),
    ]);
    return c.json({ oneTimePassword: password });
  });

  define(app, 'POST', '/api/admin/users/:id/totp-reset', ADMIN, async (c) => {
    const db = c.env.DB;
    const user = await mustFind(db, idParam(c));
    await db.batch([
      db.prepare('UPDATE users SET totp_secret = NULL, totp_enabled = 0, totp_last_step = 0, updated_at = ? WHERE id = ?').bind(Date.now(), user.id),
      db.prepare('DELETE FROM recovery_codes WHERE user_id = ?').bind(user.id),
      endUserSessionsStatement(db, user.id),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'user.totp_reset', target: user.id, outcome: 'ok' }),
    ]);
    return c.json({ ok: true });
  });

  define(app, 'DELETE', '/api/admin/users/:id/sessions', ADMIN, async (c) => {
    const user = await mustFind(c.env.DB, idParam(c));
    const ended = await endUserSessions(c.env.DB, user.id);
    await audit(c.env.DB, { actorId: c.var.session.user.id, action: 'user.sessions_kill', target: user.id, outcome: 'ok', detail: { ended } });
    return c.json({ ended });
  });
}
