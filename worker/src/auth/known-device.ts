import type { Context } from 'hono';
import { getCookie, setCookie } from 'hono/cookie';
import type { AppEnv } from '../app-env';
import { fromBase64Url, hmacKey, toBase64Url } from './encoding';

/**
 * A "known device": a browser where an account signed in before. It carries a cookie signed with
 * DEVICE_KEY naming the account (its lower-cased username) and an expiry; such a browser is not
 * held to the account-wide sign-in budget (auth/throttle.ts), so guessing from elsewhere cannot
 * lock the owner out of their own browser. It proves nothing by itself: the password (and an
 * admin's second factor) are checked as always, under the budget of the account at that address.
 */
export const DEVICE_COOKIE = 'tessera-device';
export const DEVICE_LIFETIME_MS = 30 * 24 * 60 * 60 * 1000;

const encoder = new TextEncoder();
const message = (username: string, exp: number) => encoder.encode(`tessera-device-v1\n${username}\n${exp}`);

/** The cookie's value for an account until `exp` (ms): `<username, base64url>.<exp>.<signature>`. */
export async function deviceToken(secret: string, username: string, exp: number): Promise<string> {
  const name = username.toLowerCase();
  const sig = new Uint8Array(await crypto.subtle.sign('HMAC', await hmacKey(secret), message(name, exp)));
  return `${toBase64Url(encoder.encode(name))}.${exp}.${toBase64Url(sig)}`;
}

/** Whether a cookie value is a live, untampered token of this account. */
export async function deviceTokenValid(secret: string, token: string, username: string, now = Date.now()): Promise<boolean> {
  const match = /^([A-Za-z0-9_-]{1,400})\.([1-9]\d{0,14})\.([A-Za-z0-9_-]{43})$/.exec(token);
  if (!match) return false;
  const exp = Number(match[2]);
  if (exp <= now || exp > now + DEVICE_LIFETIME_MS) return false;
  const name = new TextDecoder().decode(fromBase64Url(match[1]!));
  if (name !== username.toLowerCase()) return false;
  return crypto.subtle.verify('HMAC', await hmacKey(secret), fromBase64Url(match[3]!), message(name, exp));
}

/** Is this request's browser a known device of the account? */
export async function isKnownDevice(c: Context<AppEnv>, username: string): Promise<boolean> {
  const token = getCookie(c, DEVICE_COOKIE, 'host');
  return token !== undefined && (await deviceTokenValid(c.env.DEVICE_KEY, token, username));
}

/** After a successful sign-in: this browser is known to the account for DEVICE_LIFETIME_MS. */
export async function rememberDevice(c: Context<AppEnv>, username: string, now = Date.now()): Promise<void> {
  const token = await deviceToken(c.env.DEVICE_KEY, username, now + DEVICE_LIFETIME_MS);
  setCookie(c, DEVICE_COOKIE, token, {
    httpOnly: true,
    secure: true,
    sameSite: 'Strict',
    path: '/',
    prefix: 'host',
    maxAge: DEVICE_LIFETIME_MS / 1000,
  });
}
