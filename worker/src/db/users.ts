import type { PublicUser, Role } from '../../../contracts/api/users';

/** A user row as the Worker uses it. */
export interface UserRow {
  id: string;
  username: string;
  display_name: string;
  email: string;
  phone: string;
  role: Role;
  password_hash: string;
  must_change_password: number;
  disabled: number;
  totp_secret: string | null;
  totp_enabled: number;
  totp_last_step: number;
}

const COLUMNS =
  'id, username, display_name, email, phone, role, password_hash, must_change_password, disabled, totp_secret, totp_enabled, totp_last_step';

/** The user columns with a table alias, for queries that join users (one round trip, not two). */
export const userColumns = (alias: string) =>
  COLUMNS.split(', ')
    .map((c) => `${alias}.${c}`)
    .join(', ');

export function userByName(db: D1Database, username: string): Promise<UserRow | null> {
  return db.prepare(`SELECT ${COLUMNS} FROM users WHERE username = ?`).bind(username).first<UserRow>();
}

export function userById(db: D1Database, id: string): Promise<UserRow | null> {
  return db.prepare(`SELECT ${COLUMNS} FROM users WHERE id = ?`).bind(id).first<UserRow>();
}

export async function listUsers(db: D1Database): Promise<UserRow[]> {
  return (await db.prepare(`SELECT ${COLUMNS} FROM users ORDER BY username`).all<UserRow>()).results;
}

export async function userExists(db: D1Database, id: string): Promise<boolean> {
  return (await db.prepare('SELECT 1 AS one FROM users WHERE id = ?').bind(id).first()) !== null;
}

export interface NewUser {
  id: string;
  username: string;
  name: string;
  email: string;
  phone: string;
  role: Role;
  passwordHash: string;
}

/** A new account whose password is a one-time one (must be changed at the first sign-in). */
export function insertUserStatement(db: D1Database, u: NewUser, now = Date.now()): D1PreparedStatement {
  return db
    .prepare(
      'INSERT INTO users (id, username, display_name, email, phone, role, password_hash, must_change_password, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, 1, ?, ?)',
    )
    .bind(u.id, u.username, u.name, u.email, u.phone, u.role, u.passwordHash, now, now);
}

/** The columns a user update may write, by the field that names each. */
const FIELD_COLUMNS = { role: 'role', disabled: 'disabled', name: 'display_name', email: 'email', phone: 'phone' } as const;

export type UserFields = Partial<{ role: Role; disabled: boolean; name: string; email: string; phone: string }>;

/**
 * Writes only the fields given (none else: a request in flight never writes back a column it did
 * not mean to change, such as `disabled` from the row it loaded before an admin disabled the
 * account). `enabledOnly` writes nothing to an account disabled meanwhile. Returns the id when it
 * wrote (RETURNING), so the caller knows.
 */
export function updateUserStatement(
  db: D1Database,
  id: string,
  fields: UserFields,
  options: { enabledOnly?: boolean; now?: number } = {},
): D1PreparedStatement {
  const entries = (Object.keys(FIELD_COLUMNS) as Array<keyof UserFields>).filter((k) => fields[k] !== undefined);
  const sets = entries.map((k) => `${FIELD_COLUMNS[k]} = ?`);
  const values = entries.map((k) => (k === 'disabled' ? (fields.disabled ? 1 : 0) : fields[k]));
  return db
    .prepare(
      `UPDATE users SET ${[...sets, 'updated_at = ?'].join(', ')} WHERE id = ?${options.enabledOnly ? ' AND disabled = 0' : ''} RETURNING id`,
    )
    .bind(...values, options.now ?? Date.now(), id);
}

/** A new password hash; `oneTime` makes the user choose another at the next sign-in. */
export function setPasswordStatement(db: D1Database, id: string, hash: string, oneTime: boolean, now = Date.now()): D1PreparedStatement {
  return db
    .prepare('UPDATE users SET password_hash = ?, must_change_password = ?, updated_at = ? WHERE id = ?')
    .bind(hash, oneTime ? 1 : 0, now, id);
}

/** The same hash in a newer form (parameters raised); the one-time flag is left as it is. */
export async function rehashPassword(db: D1Database, id: string, hash: string, now = Date.now()): Promise<void> {
  await db.prepare('UPDATE users SET password_hash = ?, updated_at = ? WHERE id = ?').bind(hash, now, id).run();
}

/** Starts TOTP enrolment: the sealed secret, not yet enabled. */
export async function setTotpSecret(db: D1Database, id: string, sealed: string, now = Date.now()): Promise<void> {
  await db.prepare('UPDATE users SET totp_secret = ?, totp_last_step = 0, updated_at = ? WHERE id = ?').bind(sealed, now, id).run();
}

export function resetTotpStatement(db: D1Database, id: string, now = Date.now()): D1PreparedStatement {
  return db.prepare('UPDATE users SET totp_secret = NULL, totp_enabled = 0, totp_last_step = 0, updated_at = ? WHERE id = ?').bind(now, id);
}

/** Claims a TOTP time step, so a code works once: false when this step or a later one was used. */
export async function claimTotpStep(db: D1Database, id: string, step: number): Promise<boolean> {
  const claimed = await db.prepare('UPDATE users SET totp_last_step = ? WHERE id = ? AND totp_last_step < ?').bind(step, id, step).run();
  return (claimed.meta.changes ?? 0) === 1;
}

/** What the API shows of a user: never the hash or the TOTP secret. */
export function publicUser(user: UserRow): PublicUser {
  return {
    id: user.id,
    username: user.username,
    name: user.display_name,
    email: user.email,
    phone: user.phone,
    role: user.role,
    disabled: user.disabled === 1,
    mustChangePassword: user.must_change_password === 1,
    totpEnabled: user.totp_enabled === 1,
  };
}
