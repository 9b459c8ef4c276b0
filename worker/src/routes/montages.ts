import type { Context, Hono } from 'hono';
import type { AppEnv } from '../app-env';
import { atLeast } from '../auth/roles';
import { define } from '../auth/policy';
import { datasetPrefix } from '../db/datasets';
import { hasGrant } from '../db/grants';
import { userById } from '../db/users';
import { isMontageFile, labelPathSegmentation, parseMontageQuery, verifyMontageSignature, type MontageSigner } from '../montage-urls';
import { hasSegmentation } from '../db/segmentations';
import { loadSession } from '../auth/sessions';

/** Every refusal is this same plain 403: nothing tells a forged URL from an expired one. */
const forbidden = () => new Response('Forbidden', { status: 403, headers: { 'Content-Type': 'text/plain; charset=utf-8' } });

const CONTENT_TYPES: Record<string, string> = { png: 'image/png', json: 'application/json' };

/**
 * The R2 key a montage request may read, or null: a well-formed, unexpired signature over this
 * user, their session (the request's own cookie), dataset, object and expiry, from a user who is
 * enabled and still holds the grant.
 */
export async function authorizeMontage(
  env: Env,
  datasetId: string,
  file: string,
  params: URLSearchParams,
  session: MontageSigner | null,
): Promise<string | null> {
  const query = parseMontageQuery(params);
  const segmentation = labelPathSegmentation(file);
  if (!session || !query || query.userId !== session.userId || !/^[A-Za-z0-9-]{1,64}$/.test(datasetId)) return null;
  if (!isMontageFile(file) && !segmentation) return null;
  const db = env.DB;
  const prefix = await datasetPrefix(db, datasetId);
  if (!prefix) return null;
  const key = `${prefix}/${file}`;
  if (!(await verifyMontageSignature(env.MONTAGE_URL_KEY, session, datasetId, key, query.exp, query.sig))) return null;
  // A segmentation's files are served only while its row stands (removed, its URLs stop at once).
  if (segmentation && !(await hasSegmentation(db, datasetId, segmentation))) return null;
  // The grant is checked again now: a revoked grant or a disabled user stops working at once.
  const user = await userById(db, query.userId);
  if (!user || user.disabled || !atLeast(user.role, 'viewer')) return null;
  if (user.role !== 'admin' && !(await hasGrant(db, datasetId, user.id))) return null;
  return key;
}

/** Answers a signed request for `file` of dataset `:id` (a page, manifest, thumbnail, or a segmentation's file). */
async function serveMontageFile(c: Context<AppEnv>, file: string): Promise<Response> {
  // The session whose cookie comes with the request: a URL signed for another, or for one that ended, fails.
  const session = await loadSession(c);
  const signer = session ? { userId: session.user.id, tokenHash: session.tokenHash } : null;
  const key = await authorizeMontage(c.env, c.req.param('id') ?? '', file, new URL(c.req.url).searchParams, signer);
  if (!key) return forbidden();
  const object = await c.env.MONTAGES.get(key, { range: c.req.raw.headers, onlyIf: c.req.raw.headers });
  if (!object) return forbidden();
  const headers = new Headers({
    // Fixed by the Worker from the file name, never taken from the request or the stored metadata.
    'Content-Type': CONTENT_TYPES[file.split('.').pop()!]!,
    ETag: object.httpEtag,
    // Medical images on shared workstations: never kept in a cache.
    'Cache-Control': 'no-store',
    'Accept-Ranges': 'bytes',
  });
  if (!('body' in object) || !object.body) return new Response(null, { status: 304, headers });
  const range = object.range as { offset?: number; length?: number } | undefined;
  if (range && c.req.header('Range')) {
    const offset = range.offset ?? 0;
    const length = range.length ?? object.size - offset;
    headers.set('Content-Range', `bytes ${offset}-${offset + length - 1}/${object.size}`);
    headers.set('Content-Length', String(length));
    return new Response(object.body, { status: 206, headers });
  }
  headers.set('Content-Length', String(object.size));
  return new Response(object.body, { status: 200, headers });
}

/**
 * `GET /montages/:id/:file?u=&exp=&sig=` and `GET /montages/:id/labels/:segmentation/:file?…` with
 * the signer's session cookie: a file from R2, with ranges and ETags.
 */
export function montageRoutes(app: Hono<AppEnv>): void {
  const policy = { policy: { access: 'signature' }, answer: 'bytes' } as const;
  define(app, 'GET', '/montages/:id/:file', policy, (c) => serveMontageFile(c, c.req.param('file') ?? ''));
  define(app, 'GET', '/montages/:id/labels/:segmentation/:file', policy, (c) =>
    serveMontageFile(c, `labels/${c.req.param('segmentation') ?? ''}/${c.req.param('file') ?? ''}`),
  );
}
