import type { Context } from 'hono';
import { deleteCookie, getCookie, setCookie } from 'hono/cookie';
import { IDLE_HEADER } from '../../../contracts/idle';
import { deleteSession, insertSession, sessionWithUser, touchSession } from '../db/sessions';
import type { UserRow } from '../db/users';
import { randomBytes, sha256Hex, toBase64Url } from './encoding';

/** The cookie is `__Host-tessera`: Hono adds the prefix from `prefix: 'host'`. */
export const SESSION_COOKIE = 'tessera';
export const IDLE_TIMEOUT_MS = 30 * 60 * 1000;
export const ABSOLUTE_TIMEOUT_MS = 12 * 60 * 60 * 1000;
/** last_seen_at is written at most this often, so busy pages do not write on every request. */
const TOUCH_INTERVAL_MS = 60 * 1000;

/** When the person behind a request was last active, from IDLE_HEADER (contracts/idle.ts; malformed or absent: now, as for a navigation). */
export function lastActive(header: string | undefined, now: number): number {
  if (header === undefined || !/^\d{1,7}$/.test(header)) return now;
  return now - Number(header) * 1000;
}

export interface Session {
  tokenHash: string;
  user: UserRow;
  /** The second factor was checked at sign-in (or at enrolment). */
  mfa: boolean;
}

/** Creates a session with a fresh 256-bit token; only its SHA-256 is stored. Returns the token. */
export async function createSession(db: D1Database, userId: string, mfa: boolean, userAgent: string, now = Date.now()): Promise<string> {
  const token = toBase64Url(randomBytes(32));
  await insertSession(db, { tokenHash: await sha256Hex(token), userId, mfa, userAgent, now, expiresAt: now + ABSOLUTE_TIMEOUT_MS });
  return token;
}

/** Whether a session is still live at `now`: within its absolute lifetime, and not idle past IDLE_TIMEOUT_MS. */
export function sessionLive(row: { session_expires_at: number; session_last_seen_at: number }, now: number): boolean {
  return now < row.session_expires_at && now - row.session_last_seen_at < IDLE_TIMEOUT_MS;
}

/** The session a cookie names, if it is live and its user is enabled; refreshes its idle timer. */
export async function loadSession(c: Context, now = Date.now()): Promise<Session | null> {
  const token = getCookie(c, SESSION_COOKIE, 'host');
  if (!token || !/^[A-Za-z0-9_-]{43}$/.test(token)) return null;
  const db = c.env.DB as D1Database;
  const tokenHash = await sha256Hex(token);
  const row = await sessionWithUser(db, tokenHash);
  if (!row) return null;
  if (!sessionLive(row, now)) {
    await deleteSession(db, tokenHash);
    return null;
  }
  const { session_last_seen_at: lastSeen, session_expires_at: _expires, session_mfa: mfa, ...user } = row;
  if (user.disabled) return null;
  // The idle timer moves with the person's activity, not with the page's background reads.
  const active = Math.min(now, lastActive(c.req.header(IDLE_HEADER), now));
  if (active - lastSeen >= TOUCH_INTERVAL_MS) await touchSession(db, tokenHash, active);
  return { tokenHash, user, mfa: mfa === 1 };
}

/** Sets the session cookie with the production attributes (also over local http, which Chromium accepts). */
export function setSessionCookie(c: Context, token: string): void {
  setCookie(c, SESSION_COOKIE, token, { httpOnly: true, secure: true, sameSite: 'Strict', path: '/', prefix: 'host' });
}

export function clearSessionCookie(c: Context): void {
  deleteCookie(c, SESSION_COOKIE, { httpOnly: true, secure: true, sameSite: 'Strict', path: '/', prefix: 'host' });
}
