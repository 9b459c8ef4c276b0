import { PAGE_FILE } from '../../contracts/montage';
import { fromBase64Url, hmacKey as key, toBase64Url } from './auth/encoding';

/** Signed montage URLs live this long. */
export const URL_LIFETIME_S = 5 * 60;
/** Whether a file name is one a dataset's objects may have: a page, the manifest or the thumbnail. */
export const isMontageFile = (file: string): boolean => PAGE_FILE.test(file) || file === 'manifest.json' || file === 'thumbnail.png';

/** A segmentation's file under its dataset: `labels/<segmentation id>/page-NNN.png` or `…/manifest.json`. */
const LABEL_PATH = /^labels\/([0-9a-f]{24})\/(page-[0-9]{3,5}\.png|manifest\.json)$/;

/** The segmentation a dataset path names (its id), or null when the path is not a segmentation's file. */
export function labelPathSegmentation(path: string): string | null {
  return LABEL_PATH.exec(path)?.[1] ?? null;
}

const encoder = new TextEncoder();

/**
 * Who a URL is signed for: the user and their session (the hash of its token, as stored). A URL
 * works only with that session's cookie: copied to another user, or kept after sign-out, it fails.
 */
export interface MontageSigner {
  userId: string;
  tokenHash: string;
}

/** The exact bytes signed: user, session, dataset, object key and expiry, newline-separated. */
function message(signer: MontageSigner, datasetId: string, objectKey: string, exp: number): Uint8Array<ArrayBuffer> {
  return new Uint8Array(encoder.encode(`tessera-montage-v2\n${signer.userId}\n${signer.tokenHash}\n${datasetId}\n${objectKey}\n${exp}`));
}

/**
 * `/montages/<dataset>/<file>?u=&exp=&sig=`, valid for URL_LIFETIME_S from now, with the signer's
 * session only. `file` may be a segmentation's path (`labels/<id>/<file>`).
 */
export async function signMontageUrl(
  secret: string,
  signer: MontageSigner,
  datasetId: string,
  objectPrefix: string,
  file: string,
  now = Date.now(),
): Promise<{ url: string; exp: number }> {
  const exp = Math.floor(now / 1000) + URL_LIFETIME_S;
  const sig = new Uint8Array(
    await crypto.subtle.sign('HMAC', await key(secret), message(signer, datasetId, `${objectPrefix}/${file}`, exp)),
  );
  const query = new URLSearchParams({ u: signer.userId, exp: String(exp), sig: toBase64Url(sig) });
  const path = file.split('/').map(encodeURIComponent).join('/');
  return { url: `/montages/${encodeURIComponent(datasetId)}/${path}?${query}`, exp };
}

/** The parts of a montage request, if they are well-formed at all. */
export function parseMontageQuery(
  query: URLSearchParams,
  now = Date.now(),
): { userId: string; exp: number; sig: Uint8Array<ArrayBuffer> } | null {
  const userId = query.get('u') ?? '';
  const expText = query.get('exp') ?? '';
  const sigText = query.get('sig') ?? '';
  // Canonical forms only (no leading zeros, no spare bits in the last base64 character), so no
  // second spelling of a signed URL exists.
  if (!/^[A-Za-z0-9-]{1,64}$/.test(userId) || !/^[1-9]\d{0,11}$/.test(expText) || !/^[A-Za-z0-9_-]{43}$/.test(sigText)) return null;
  const exp = Number(expText);
  const nowS = Math.floor(now / 1000);
  if (exp <= nowS || exp > nowS + URL_LIFETIME_S + 60) return null;
  const sig = fromBase64Url(sigText);
  if (toBase64Url(sig) !== sigText) return null;
  return { userId, exp, sig };
}

/** Checks a signature with crypto.subtle.verify (constant time). */
export async function verifyMontageSignature(
  secret: string,
  signer: MontageSigner,
  datasetId: string,
  objectKey: string,
  exp: number,
  sig: Uint8Array<ArrayBuffer>,
): Promise<boolean> {
  return crypto.subtle.verify('HMAC', await key(secret), sig, message(signer, datasetId, objectKey, exp));
}
