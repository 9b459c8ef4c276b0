import { Secret, TOTP } from 'otpauth';
import { fromBase64Url, randomBytes, sha256Hex, toBase64Url } from './encoding';

/** RFC 6238 TOTP with the usual authenticator-app parameters: SHA-1, 6 digits, 30 s. */
function totpFor(secretBase32: string, label = 'Tessera'): TOTP {
  return new TOTP({ issuer: 'Tessera', label, algorithm: 'SHA1', digits: 6, period: 30, secret: Secret.fromBase32(secretBase32) });
}

/** A new random 160-bit TOTP secret (base32) and its otpauth:// URI for the authenticator app. */
export function newTotpSecret(username: string): { secret: string; uri: string } {
  const secret = new Secret({ size: 20 }).base32;
  return { secret, uri: totpFor(secret, username).toString() };
}

/**
 * Checks a 6-digit code, allowing one step of clock drift either way. Returns the time step it
 * matched, which must be greater than the last step accepted (each code works only once).
 */
export function checkTotp(secretBase32: string, code: string, lastStep: number, now = Date.now()): number | null {
  if (!/^\d{6}$/.test(code)) return null;
  const delta = totpFor(secretBase32).validate({ token: code, timestamp: now, window: 1 });
  if (delta === null) return null;
  const step = Math.floor(now / 30_000) + delta;
  return step > lastStep ? step : null;
}

/** The code for a secret at a time (tests and the local demo print it). */
export function totpCode(secretBase32: string, now = Date.now()): string {
  return totpFor(secretBase32).generate({ timestamp: now });
}

async function aesKey(keyMaterial: string): Promise<CryptoKey> {
  const raw = await crypto.subtle.digest('SHA-256', new TextEncoder().encode(keyMaterial));
  return crypto.subtle.importKey('raw', raw, 'AES-GCM', false, ['encrypt', 'decrypt']);
}

/** Encrypts a TOTP secret for storage with AES-GCM under the TOTP_KEY secret: `v1.<iv>.<ciphertext>`. */
export async function sealSecret(secret: string, keyMaterial: string): Promise<string> {
  const iv = randomBytes(12);
  const sealed = await crypto.subtle.encrypt({ name: 'AES-GCM', iv }, await aesKey(keyMaterial), new TextEncoder().encode(secret));
  return `v1.${toBase64Url(iv)}.${toBase64Url(new Uint8Array(sealed))}`;
}

/** Decrypts what sealSecret made; throws when it was tampered with or the key is wrong. */
export async function openSecret(sealed: string, keyMaterial: string): Promise<string> {
  const [version, iv, data] = sealed.split('.');
  if (version !== 'v1' || !iv || !data) throw new Error('unknown sealed secret format');
  const plain = await crypto.subtle.decrypt({ name: 'AES-GCM', iv: fromBase64Url(iv) }, await aesKey(keyMaterial), fromBase64Url(data));
  return new TextDecoder().decode(plain);
}

/** Bytes of randomness in a recovery code: 128 bits, so its plain SHA-256 cannot be searched. */
export const RECOVERY_CODE_BYTES = 16;
/** A recovery code as typed: 32 hex digits in groups of four (the contracts' one-time code). */
export { ONE_TIME_CODE as RECOVERY_CODE } from '../../../contracts/api/session';

/** Ten one-time recovery codes (xxxx-xxxx-…, 128 bits each) and the hashes that are stored. */
export async function newRecoveryCodes(): Promise<{ codes: string[]; hashes: string[] }> {
  const codes = Array.from({ length: 10 }, newOneTimeCode);
  return { codes, hashes: await Promise.all(codes.map(hashOneTimeCode)) };
}

/** A random one-time code of 128 bits, as 32 hex digits in groups of four (recovery codes, invitations). */
export function newOneTimeCode(): string {
  const hex = Array.from(randomBytes(RECOVERY_CODE_BYTES), (b) => b.toString(16).padStart(2, '0')).join('');
  return hex.match(/.{4}/g)!.join('-');
}

/** The stored form of a one-time code (normalised, SHA-256: the codes carry 128 random bits, not guessable). */
export function hashOneTimeCode(code: string): Promise<string> {
  return sha256Hex(code.trim().toLowerCase());
}
