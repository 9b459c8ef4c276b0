import type { InvitePurpose } from '../../../contracts/api/admin';

export type { InvitePurpose };

/**
 * The statements that make an invitation: the user's older ones of that purpose go (one live
 * invitation per purpose), then the new one's hash is kept.
 */
export function newInviteStatements(
  db: D1Database,
  invite: { codeHash: string; userId: string; purpose: InvitePurpose; createdBy: string; expiresAt: number },
  now = Date.now(),
): D1PreparedStatement[] {
  return [
    deleteInvitesStatement(db, invite.userId, invite.purpose),
    db
      .prepare('INSERT INTO invites (code_hash, user_id, purpose, created_by, created_at, expires_at) VALUES (?, ?, ?, ?, ?, ?)')
      .bind(invite.codeHash, invite.userId, invite.purpose, invite.createdBy, now, invite.expiresAt),
  ];
}

/** The user a live invitation of this purpose belongs to, or null (unknown, expired or used). */
export async function inviteOwner(db: D1Database, codeHash: string, purpose: InvitePurpose, now = Date.now()): Promise<string | null> {
  const row = await db
    .prepare('SELECT user_id FROM invites WHERE code_hash = ? AND purpose = ? AND expires_at > ?')
    .bind(codeHash, purpose, now)
    .first<{ user_id: string }>();
  return row?.user_id ?? null;
}

/**
 * Accepts an invitation link, as one batch: while the invitation is live, the password is set and
 * the account's sessions end; then the invitation is spent. The last statement returns a row only
 * when it was live, so of two submits of the same link exactly one changes anything.
 */
export function acceptPasswordInviteStatements(
  db: D1Database,
  a: { codeHash: string; userId: string; passwordHash: string },
  now = Date.now(),
): D1PreparedStatement[] {
  const live = "EXISTS (SELECT 1 FROM invites WHERE code_hash = ?1 AND purpose = 'password' AND expires_at > ?2 AND user_id = ?3)";
  return [
    db
      .prepare(`UPDATE users SET password_hash = ?4, must_change_password = 0, updated_at = ?2 WHERE id = ?3 AND ${live}`)
      .bind(a.codeHash, now, a.userId, a.passwordHash),
    db.prepare(`DELETE FROM sessions WHERE user_id = ?3 AND ${live}`).bind(a.codeHash, now, a.userId),
    db
      .prepare("DELETE FROM invites WHERE code_hash = ?1 AND purpose = 'password' AND expires_at > ?2 AND user_id = ?3 RETURNING user_id")
      .bind(a.codeHash, now, a.userId),
  ];
}

export function deleteInvitesStatement(db: D1Database, userId: string, purpose: InvitePurpose): D1PreparedStatement {
  return db.prepare('DELETE FROM invites WHERE user_id = ? AND purpose = ?').bind(userId, purpose);
}

/** Removes expired invitations (the hourly clean-up). */
export async function pruneInvites(db: D1Database, now: number): Promise<number> {
  return (await db.prepare('DELETE FROM invites WHERE expires_at <= ?').bind(now).run()).meta.changes ?? 0;
}

/** Is a live enrolment code (of purpose 'totp') there for this user? */
export async function hasLiveInvite(db: D1Database, userId: string, purpose: InvitePurpose, now = Date.now()): Promise<boolean> {
  const row = await db
    .prepare('SELECT 1 AS one FROM invites WHERE user_id = ? AND purpose = ? AND expires_at > ?')
    .bind(userId, purpose, now)
    .first();
  return row !== null;
}

/**
 * Confirms a TOTP enrolment as one batch: while the account is not enrolled and its enrolment code
 * is live, its recovery codes are replaced, this session passes its second factor and the second
 * factor is enabled; then the code is spent. Every statement holds only under that condition, so
 * of two confirms at once exactly one changes anything (the second cannot replace the codes the
 * first answer showed). `enabled` is the index of the enabling statement: its change count says whether it took.
 */
export function confirmTotpStatements(
  db: D1Database,
  c: { userId: string; step: number; hashes: readonly string[]; tokenHash: string },
  now = Date.now(),
): { statements: D1PreparedStatement[]; enabled: number } {
  const open =
    "EXISTS (SELECT 1 FROM invites WHERE user_id = ?1 AND purpose = 'totp' AND expires_at > ?2) AND EXISTS (SELECT 1 FROM users WHERE id = ?1 AND totp_enabled = 0)";
  const statements = [
    db.prepare(`DELETE FROM recovery_codes WHERE user_id = ?1 AND ${open}`).bind(c.userId, now),
    ...c.hashes.map((h) =>
      db.prepare(`INSERT INTO recovery_codes (user_id, code_hash) SELECT ?1, ?3 WHERE ${open}`).bind(c.userId, now, h),
    ),
    db.prepare(`UPDATE sessions SET mfa = 1 WHERE token_hash = ?3 AND ${open}`).bind(c.userId, now, c.tokenHash),
    db
      .prepare(`UPDATE users SET totp_enabled = 1, totp_last_step = ?3, updated_at = ?2 WHERE id = ?1 AND ${open}`)
      .bind(c.userId, now, c.step),
    deleteInvitesStatement(db, c.userId, 'totp'),
  ];
  return { statements, enabled: statements.length - 2 };
}
