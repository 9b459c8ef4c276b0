/** Base64url without padding, for tokens, salts and signatures. */
export function toBase64Url(bytes: Uint8Array): string {
  let binary = '';
  for (const b of bytes) binary += String.fromCharCode(b);
  return btoa(binary).replaceAll('+', '-').replaceAll('/', '_').replace(/=+$/, '');
}

/** Decodes base64url; throws on anything else. */
export function fromBase64Url(text: string): Uint8Array<ArrayBuffer> {
  if (!/^[A-Za-z0-9_-]*$/.test(text)) throw new Error('not base64url');
  const binary = atob(text.replaceAll('-', '+').replaceAll('_', '/') + '='.repeat((4 - (text.length % 4)) % 4));
  return Uint8Array.from(binary, (c) => c.charCodeAt(0));
}

/** `n` random bytes from the platform's CSPRNG. */
export function randomBytes(n: number): Uint8Array<ArrayBuffer> {
  return crypto.getRandomValues(new Uint8Array(n));
}

/** Lower-case hex SHA-256 (contracts/digest.ts, shared with the converter and the viewer). */
export { sha256Hex, toHex } from '../../../contracts/digest';

// One import per HMAC secret for the isolate's life (every signed URL and cookie checks one).
const hmacKeys = new Map<string, Promise<CryptoKey>>();

/** The HMAC-SHA-256 key of a secret, imported once. */
export function hmacKey(secret: string): Promise<CryptoKey> {
  let imported = hmacKeys.get(secret);
  if (!imported) {
    imported = crypto.subtle.importKey('raw', new TextEncoder().encode(secret), { name: 'HMAC', hash: 'SHA-256' }, false, [
      'sign',
      'verify',
    ]);
    hmacKeys.set(secret, imported);
  }
  return imported;
}
