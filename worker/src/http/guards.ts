import type { Context, MiddlewareHandler } from 'hono';
import { bodyLimit } from 'hono/body-limit';
import type { z } from 'zod';
import { MAX_START_BODY_BYTES, MAX_UPLOAD_OBJECT_BYTES, UPLOAD_OBJECT_PATH, UPLOAD_START_PATH } from '../../../contracts/uploads';
import { ApiError, invalidRequest } from '../errors';

/** Largest JSON body the API accepts. */
export const MAX_BODY_BYTES = 64 * 1024;
const SAFE = new Set(['GET', 'HEAD', 'OPTIONS']);

/**
 * The body a state-changing request may carry: JSON of at most MAX_BODY_BYTES, but for an upload's
 * start (its manifest) and its objects (the one binary body: a page, whose route checks its type,
 * size and SHA-256 against the manifest).
 */
function bodyRule(method: string, path: string): { json: boolean; max: number } {
  if (method === 'PUT' && UPLOAD_OBJECT_PATH.test(path)) return { json: false, max: MAX_UPLOAD_OBJECT_BYTES };
  if (method === 'POST' && path === UPLOAD_START_PATH) return { json: true, max: MAX_START_BODY_BYTES };
  return { json: true, max: MAX_BODY_BYTES };
}

/**
 * CSRF and body rules for state-changing requests: the Origin must be this site's own and
 * Sec-Fetch-Site must not be cross-site; bodies are JSON only and at most MAX_BODY_BYTES (bodyRule).
 */
export function requestGuards(): MiddlewareHandler[] {
  const origin: MiddlewareHandler = async (c, next) => {
    if (SAFE.has(c.req.method)) return next();
    const own = new URL(c.req.url).origin;
    const site = c.req.header('Sec-Fetch-Site');
    if (c.req.header('Origin') !== own || (site !== undefined && site !== 'same-origin' && site !== 'none')) {
      throw new ApiError(403, 'cross_origin', 'This request must come from the Tessera site itself.');
    }
    const length = c.req.header('Content-Length');
    const hasBody = (length !== undefined && length !== '0') || c.req.header('Transfer-Encoding') !== undefined;
    if (
      hasBody &&
      bodyRule(c.req.method, c.req.path).json &&
      !/^application\/json(;\s*charset=utf-8)?$/i.test(c.req.header('Content-Type') ?? '')
    ) {
      throw new ApiError(415, 'unsupported_media_type', 'Send the request body as application/json.');
    }
    return next();
  };
  // One body limit per size bodyRule names, made once.
  const limits = new Map(
    [MAX_BODY_BYTES, MAX_START_BODY_BYTES, MAX_UPLOAD_OBJECT_BYTES].map((max) => [
      max,
      bodyLimit({
        maxSize: max,
        onError: () => {
          throw new ApiError(413, 'body_too_large', `The request body is over ${max} bytes.`);
        },
      }),
    ]),
  );
  return [origin, async (c, next) => (SAFE.has(c.req.method) ? next() : limits.get(bodyRule(c.req.method, c.req.path).max)!(c, next))];
}

/** Parses and validates the JSON body in one step; field errors come back per field. */
export async function readJson<S extends z.ZodType>(c: Context, schema: S): Promise<z.infer<S>> {
  let body: unknown;
  try {
    body = await c.req.json();
  } catch (err) {
    if (err instanceof ApiError) throw err;
    throw new ApiError(400, 'invalid_json', 'The request body is not valid JSON.');
  }
  const result = schema.safeParse(body);
  if (result.success) return result.data;
  const fields: Record<string, string> = {};
  for (const issue of result.error.issues) {
    const key = issue.path.join('.') || '_';
    fields[key] ??= issue.message;
  }
  throw invalidRequest(fields);
}

/** An opaque id from the path: UUID-like text only, so nothing odd reaches a query or a log line. */
export function idParam(c: Context, name = 'id'): string {
  const value = c.req.param(name) ?? '';
  if (!/^[A-Za-z0-9-]{1,64}$/.test(value)) throw new ApiError(404, 'not_found', 'No such resource.');
  return value;
}
