import type { Role } from '../auth/roles';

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

const COLUMNS = 'id, username, display_name, email, phone, role, password_hash, must_change_password, disabled, totp_secret, totp_enabled, totp_last_step';

/** The user columns with a table alias, for queries that join users (one round trip, not two). */
export const userColumns = (alias: string) => COLUMNS.split(', ').map((c) => `${alias}.${c}`).join(', ');

export function userByName(db: D1Database, username: string): Promise<UserRow | null> {
  return db.prepare(`SELECT ${COLUMNS} FROM users WHERE username = ?`).bind(username).first<UserRow>();
}

export function userById(db: D1Database, id: string): Promise<UserRow | null> {
  return db.prepare(`SELECT ${COLUMNS} FROM users WHERE id = ?`).bind(id).first<UserRow>();
}

/** What the API shows of a user: never the hash or the TOTP secret. */
export function publicUser(user: UserRow) {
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

export type PublicUser = ReturnType<typeof publicUser>;
