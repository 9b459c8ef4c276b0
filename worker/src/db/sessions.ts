import { userColumns, type UserRow } from './users';

/** A session row joined with its user: what every authenticated request reads, in one query. */
export type SessionWithUser = UserRow & { session_last_seen_at: number; session_expires_at: number; session_mfa: number };

export interface NewSession {
  tokenHash: string;
  userId: string;
  mfa: boolean;
  userAgent: string;
  now: number;
  expiresAt: number;
}

export async function insertSession(db: D1Database, s: NewSession): Promise<void> {
  await db
    .prepare(
      'INSERT INTO sessions (token_hash, user_id, created_at, last_seen_at, expires_at, user_agent, mfa) VALUES (?, ?, ?, ?, ?, ?, ?)',
    )
    .bind(s.tokenHash, s.userId, s.now, s.now, s.expiresAt, s.userAgent.slice(0, 200), s.mfa ? 1 : 0)
    .run();
}

/** A session and its user by the token's hash (no row when there is none), as a statement for batches. */
export function sessionWithUserStatement(db: D1Database, tokenHash: string): D1PreparedStatement {
  return db
    .prepare(
      `SELECT s.last_seen_at AS session_last_seen_at, s.expires_at AS session_expires_at, s.mfa AS session_mfa, ${userColumns('u')} FROM sessions s JOIN users u ON u.id = s.user_id WHERE s.token_hash = ?`,
    )
    .bind(tokenHash);
}

export function sessionWithUser(db: D1Database, tokenHash: string): Promise<SessionWithUser | null> {
  return sessionWithUserStatement(db, tokenHash).first<SessionWithUser>();
}

export async function touchSession(db: D1Database, tokenHash: string, now: number): Promise<void> {
  await db.prepare('UPDATE sessions SET last_seen_at = ? WHERE token_hash = ?').bind(now, tokenHash).run();
}

export async function deleteSession(db: D1Database, tokenHash: string): Promise<void> {
  await db.prepare('DELETE FROM sessions WHERE token_hash = ?').bind(tokenHash).run();
}

/** The statement that ends every session of a user, for batches with the change that causes it. */
export function deleteUserSessionsStatement(db: D1Database, userId: string): D1PreparedStatement {
  return db.prepare('DELETE FROM sessions WHERE user_id = ?').bind(userId);
}

/** Ends every session of a user; returns how many there were. */
export async function deleteUserSessions(db: D1Database, userId: string): Promise<number> {
  return (await deleteUserSessionsStatement(db, userId).run()).meta.changes ?? 0;
}

/** Removes sessions past their absolute expiry (idle ones are removed when next presented). */
export async function pruneSessions(db: D1Database, now: number): Promise<number> {
  const result = await db.prepare('DELETE FROM sessions WHERE expires_at < ?').bind(now).run();
  return result.meta.changes ?? 0;
}

/** A user's live sessions, newest use first. */
export async function sessionsOf(db: D1Database, userId: string, now: number) {
  const { results } = await db
    .prepare(
      'SELECT token_hash, created_at, last_seen_at, user_agent FROM sessions WHERE user_id = ? AND expires_at > ? ORDER BY last_seen_at DESC LIMIT 100',
    )
    .bind(userId, now)
    .all<{ token_hash: string; created_at: number; last_seen_at: number; user_agent: string }>();
  return results;
}

/** Ends every session of a user but this one ("sign out everywhere else"); returns how many ended. */
export async function deleteOtherSessions(db: D1Database, userId: string, keepTokenHash: string): Promise<number> {
  return (
    (await db.prepare('DELETE FROM sessions WHERE user_id = ? AND token_hash <> ?').bind(userId, keepTokenHash).run()).meta.changes ?? 0
  );
}
