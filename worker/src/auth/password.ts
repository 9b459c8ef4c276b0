import passwords from '@zxcvbn-ts/language-common/dist/passwords.json.mjs';
import { MAX_PASSWORD_LENGTH, MIN_PASSWORD_LENGTH } from '../../../contracts/api/users';
import { fromBase64Url, randomBytes, toBase64Url } from './encoding';

/**
 * Password hashing shared by the Worker and the Node admin CLI (Web Crypto in both):
 * PBKDF2-HMAC-SHA256 over HMAC-SHA256(pepper, password), 16-byte salt. The stored string names
 * its parameters, `pbkdf2-sha256$<iterations>$<salt>$<hash>`, so they can be raised later.
 */

/** Cloudflare's production runtime refuses PBKDF2 above 100,000 iterations; local workerd does not. */
export const MAX_PBKDF2_ITERATIONS = 100_000;
export const PBKDF2_ITERATIONS = 100_000;

const encoder = new TextEncoder();

async function peppered(password: string, pepper: string): Promise<Uint8Array<ArrayBuffer>> {
  const key = await crypto.subtle.importKey('raw', encoder.encode(pepper), { name: 'HMAC', hash: 'SHA-256' }, false, ['sign']);
  return new Uint8Array(await crypto.subtle.sign('HMAC', key, encoder.encode(password)));
}

async function derive(
  password: string,
  pepper: string,
  salt: Uint8Array<ArrayBuffer>,
  iterations: number,
): Promise<Uint8Array<ArrayBuffer>> {
  if (iterations > MAX_PBKDF2_ITERATIONS) throw new Error(`PBKDF2 iterations ${iterations} exceed the production cap`);
  const key = await crypto.subtle.importKey('raw', await peppered(password, pepper), 'PBKDF2', false, ['deriveBits']);
  return new Uint8Array(await crypto.subtle.deriveBits({ name: 'PBKDF2', hash: 'SHA-256', salt, iterations }, key, 256));
}

/** Hashes a password with a fresh salt. */
export async function hashPassword(password: string, pepper: string, iterations = PBKDF2_ITERATIONS): Promise<string> {
  const salt = randomBytes(16);
  const hash = await derive(password, pepper, salt, iterations);
  return `pbkdf2-sha256$${iterations}$${toBase64Url(salt)}$${toBase64Url(hash)}`;
}

/** Constant-time comparison of two byte strings of any length. */
export function timingSafeEqual(a: Uint8Array, b: Uint8Array): boolean {
  let diff = a.length ^ b.length;
  for (let i = 0; i < Math.max(a.length, b.length); i++) diff |= (a[i] ?? 0) ^ (b[i] ?? 0);
  return diff === 0;
}

/** Checks a password against a stored string; malformed strings never match. */
export async function verifyPassword(password: string, stored: string, pepper: string): Promise<boolean> {
  const parts = stored.split('$');
  const iterations = Number(parts[1]);
  if (parts.length !== 4 || parts[0] !== 'pbkdf2-sha256' || !Number.isInteger(iterations) || iterations < 1) return false;
  try {
    const hash = await derive(password, pepper, fromBase64Url(parts[2]!), iterations);
    return timingSafeEqual(hash, fromBase64Url(parts[3]!));
  } catch {
    return false;
  }
}

/** True when a stored hash uses other parameters than today's, so sign-in should rehash it. */
export function needsRehash(stored: string): boolean {
  return stored.split('$')[1] !== String(PBKDF2_ITERATIONS);
}

let common: Set<string> | undefined;

/** Why a new password is refused, or null. Length only, no composition rules, plus a common list. */
export function passwordProblem(password: string, context: string[] = []): string | null {
  const length = [...password].length;
  if (length < MIN_PASSWORD_LENGTH) return `Use at least ${MIN_PASSWORD_LENGTH} characters.`;
  if (length > MAX_PASSWORD_LENGTH) return `Use at most ${MAX_PASSWORD_LENGTH} characters.`;
  common ??= new Set(passwords as string[]);
  const lower = password.toLowerCase();
  // The list holds few long entries, so a common word padded with digits or symbols counts too
  // ("Password1234!", "sunshine2026").
  const core = lower.replace(/^[^a-z]+|[^a-z]+$/g, '');
  if (common.has(lower) || (core.length >= 4 && common.has(core)) || /^(.)\1+$/.test(password))
    return 'This password is too common; choose another.';
  if (context.some((word) => word.length >= 3 && lower.includes(word.toLowerCase()))) return 'Do not use your username in your password.';
  return null;
}

/** A random one-time password: 20 characters from an unambiguous alphabet (about 100 bits). */
export function generatePassword(): string {
  const alphabet = 'abcdefghijkmnpqrstuvwxyzABCDEFGHJKLMNPQRSTUVWXYZ23456789';
  const bytes = randomBytes(40);
  let out = '';
  for (const b of bytes) {
    if (b >= 224) continue; // 224 = 4 × 56: rejection keeps the choice uniform
    out += alphabet[b % alphabet.length];
    if (out.length === 20) break;
  }
  return out.length === 20 ? out : generatePassword();
}
