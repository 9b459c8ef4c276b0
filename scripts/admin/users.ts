import { generatePassword, hashPassword, passwordProblem } from '../../worker/src/auth/password';
import { hashOneTimeCode, newOneTimeCode } from '../../worker/src/auth/totp';
import { INVITE_TTL_MS, type InvitePurpose } from '../../contracts/api/admin';
import { ROLES, type Role } from '../../contracts/api/users';
import { InputError } from '../../converter/errors';
import { auditStatement, type Statement, type Store } from '../lib/store';

/** The admin CLI's operations on users, grants, sessions and the audit log, over a local or remote store. */

interface UserRow {
  id: string;
  username: string;
  role: Role;
  disabled: number;
  totp_enabled: number;
}

export function checkRole(role: string | undefined): Role {
  if (!role || !(ROLES as readonly string[]).includes(role)) throw new InputError(`--role must be one of ${ROLES.join(', ')}`);
  return role as Role;
}

/** A change and its audit row (actor: the operator, `--as`), written together or not at all. */
function audited(
  store: Store,
  statements: Statement[],
  action: string,
  target: string,
  detail: Record<string, unknown> = {},
): Promise<void> {
  return store.batch([...statements, auditStatement(store, action, target, detail, 'admin-cli')]);
}

const endSessions = (userId: string): Statement => ['DELETE FROM sessions WHERE user_id = ?', [userId]];

export async function findUser(store: Store, username: string): Promise<UserRow> {
  const [user] = await store.query<UserRow>('SELECT id, username, role, disabled, totp_enabled FROM users WHERE username = ?', [username]);
  if (!user) throw new InputError(`no user named ${username}`);
  return user;
}

/** A given password must pass the same policy as in the app; none given means a one-time one. */
async function passwordFor(
  pepper: string,
  given: string | undefined,
  username: string,
): Promise<{ hash: string; password: string; oneTime: boolean }> {
  if (given !== undefined) {
    const problem = passwordProblem(given, [username]);
    if (problem) throw new InputError(problem);
    return { hash: await hashPassword(given, pepper), password: given, oneTime: false };
  }
  const password = generatePassword();
  return { hash: await hashPassword(password, pepper), password, oneTime: true };
}

export async function addUser(
  store: Store,
  pepper: string,
  options: {
    username: string;
    role: Role;
    name?: string;
    email?: string;
    phone?: string;
    password?: string;
    totpSecretSealed?: string;
    mustChange?: boolean;
  },
): Promise<{ id: string; password: string; oneTime: boolean }> {
  if (!/^[A-Za-z0-9._-]{3,64}$/.test(options.username))
    throw new InputError('usernames are 3 to 64 letters, digits, dots, dashes or underscores');
  const existing = await store.query('SELECT 1 FROM users WHERE username = ?', [options.username]);
  if (existing.length) throw new InputError(`the username ${options.username} is taken`);
  const { hash, password, oneTime } = await passwordFor(pepper, options.password, options.username);
  const id = crypto.randomUUID();
  const now = Date.now();
  await audited(
    store,
    [
      [
        'INSERT INTO users (id, username, display_name, email, phone, role, password_hash, must_change_password, totp_secret, totp_enabled, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)',
        [
          id,
          options.username,
          options.name ?? '',
          options.email ?? '',
          options.phone ?? '',
          options.role,
          hash,
          oneTime || options.mustChange ? 1 : 0,
          options.totpSecretSealed ?? null,
          options.totpSecretSealed ? 1 : 0,
          now,
          now,
        ],
      ],
    ],
    'user.create',
    id,
    { username: options.username, role: options.role },
  );
  return { id, password, oneTime };
}

export async function setRole(store: Store, username: string, role: Role): Promise<void> {
  const user = await findUser(store, username);
  await audited(
    store,
    [['UPDATE users SET role = ?, updated_at = ? WHERE id = ?', [role, Date.now(), user.id]], endSessions(user.id)],
    'user.update',
    user.id,
    { role },
  );
}

export async function setDisabled(store: Store, username: string, disabled: boolean): Promise<void> {
  const user = await findUser(store, username);
  await audited(
    store,
    [
      ['UPDATE users SET disabled = ?, updated_at = ? WHERE id = ?', [disabled ? 1 : 0, Date.now(), user.id]],
      ...(disabled ? [endSessions(user.id)] : []),
    ],
    'user.update',
    user.id,
    { disabled },
  );
}

export async function resetPassword(
  store: Store,
  pepper: string,
  username: string,
  given?: string,
): Promise<{ password: string; oneTime: boolean }> {
  const user = await findUser(store, username);
  const { hash, password, oneTime } = await passwordFor(pepper, given, username);
  await audited(
    store,
    [
      [
        'UPDATE users SET password_hash = ?, must_change_password = ?, updated_at = ? WHERE id = ?',
        [hash, oneTime ? 1 : 0, Date.now(), user.id],
      ],
      endSessions(user.id),
    ],
    'user.password_reset',
    user.id,
  );
  return { password, oneTime };
}

export async function resetTotp(store: Store, username: string): Promise<void> {
  const user = await findUser(store, username);
  await audited(
    store,
    [
      ['UPDATE users SET totp_secret = NULL, totp_enabled = 0, totp_last_step = 0, updated_at = ? WHERE id = ?', [Date.now(), user.id]],
      ['DELETE FROM recovery_codes WHERE user_id = ?', [user.id]],
      endSessions(user.id),
    ],
    'user.totp_reset',
    user.id,
  );
}

export async function killSessions(store: Store, username: string): Promise<void> {
  const user = await findUser(store, username);
  await audited(store, [endSessions(user.id)], 'user.sessions_kill', user.id);
}

export async function setGrant(store: Store, username: string, datasetId: string, granted: boolean): Promise<void> {
  const user = await findUser(store, username);
  const [dataset] = await store.query('SELECT id FROM datasets WHERE id = ?', [datasetId]);
  if (!dataset) throw new InputError(`no dataset with id ${datasetId}`);
  const change: Statement = granted
    ? [
        'INSERT INTO dataset_grants (dataset_id, user_id, granted_at) VALUES (?, ?, ?) ON CONFLICT DO NOTHING',
        [datasetId, user.id, Date.now()],
      ]
    : ['DELETE FROM dataset_grants WHERE dataset_id = ? AND user_id = ?', [datasetId, user.id]];
  await audited(store, [change], granted ? 'grant.add' : 'grant.revoke', datasetId, { userId: user.id });
}

export function listUsers(store: Store) {
  return store.query<UserRow>('SELECT id, username, role, disabled, totp_enabled FROM users ORDER BY username');
}

export function auditEntries(store: Store, since: number, limit: number) {
  return store.query<{ seq: number; at: number; actor_id: string | null; action: string; target: string; outcome: string; detail: string }>(
    'SELECT seq, at, actor_id, action, target, outcome, detail FROM audit_log WHERE at >= ? ORDER BY seq DESC LIMIT ?',
    [since, limit],
  );
}

/**
 * A one-time invitation for a user (the Worker's format: 128 bits, only the hash stored): 'totp'
 * lets the account enrol its second factor in the browser, 'password' is a link to choose a password.
 * Older invitations of that purpose stop working.
 */
export async function createInvite(store: Store, username: string, purpose: InvitePurpose): Promise<{ code: string; expiresAt: number }> {
  const user = await findUser(store, username);
  if (purpose === 'totp' && user.totp_enabled) throw new InputError(`${username} has a second factor already; run user totp-reset first`);
  const code = newOneTimeCode();
  const now = Date.now();
  const expiresAt = now + INVITE_TTL_MS[purpose];
  await audited(
    store,
    [
      ['DELETE FROM invites WHERE user_id = ? AND purpose = ?', [user.id, purpose]],
      [
        'INSERT INTO invites (code_hash, user_id, purpose, created_by, created_at, expires_at) VALUES (?, ?, ?, ?, ?, ?)',
        [await hashOneTimeCode(code), user.id, purpose, `cli:${store.operator}`.slice(0, 128), now, expiresAt],
      ],
    ],
    'user.invite',
    user.id,
    { purpose, expiresAt },
  );
  return { code, expiresAt };
}
