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
