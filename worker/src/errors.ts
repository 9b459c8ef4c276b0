import type { Context } from 'hono';
import type { ContentfulStatusCode } from 'hono/utils/http-status';

/** The one error type handlers throw; the funnel in index.ts turns it into the JSON envelope. */
export class ApiError extends Error {
  constructor(
    readonly status: ContentfulStatusCode,
    readonly code: string,
    message: string,
    /** Per-field messages for a form (validation errors). */
    readonly fields?: Record<string, string>,
    readonly headers?: Record<string, string>,
  ) {
    super(message);
    this.name = 'ApiError';
  }
}

/** The one answer to a request whose fields do not pass: 400 with a message per field. */
export function invalidRequest(fields: Record<string, string>): ApiError {
  return new ApiError(400, 'invalid_request', 'Some fields are missing or invalid.', fields);
}

/** The JSON error envelope every failure answers with: `{ error: { code, message, fields? } }`. */
export function errorBody(code: string, message: string, fields?: Record<string, string>) {
  return { error: fields ? { code, message, fields } : { code, message } };
}

/**
 * The only error handler of the app. An ApiError keeps its status, code and message; anything else
 * is logged here and answered with a plain 500 that reveals nothing about the internals.
 */
export function onError(err: Error, c: Context): Response {
  if (err instanceof ApiError) {
    return c.json(errorBody(err.code, err.message, err.fields), err.status, err.headers);
  }
  console.error('unhandled error', err);
  return c.json(errorBody('internal', 'Something went wrong on our side.'), 500);
}

/** Unknown routes under the Worker answer with the same envelope. */
export function onNotFound(c: Context): Response {
  return c.json(errorBody('not_found', 'No such resource.'), 404);
}
