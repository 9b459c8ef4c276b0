import type { Context, Hono, MiddlewareHandler } from 'hono';
import type { ContentfulStatusCode } from 'hono/utils/http-status';
import type { z } from 'zod';
import type { Role } from '../../../contracts/api/users';
import type { AppEnv } from '../app-env';
import { auditDenial } from './budgets';
import { datasetAccess } from '../db/grants';
import { ApiError } from '../errors';
import { readJson } from '../http/guards';
import { atLeast } from './roles';
import { loadSession, type Session } from './sessions';

/**
 * Every route declares who may call it; a route without a declaration is refused (the app will not
 * even start, see assertEveryRouteHasPolicy).
 * - public: anyone.
 * - signed-in: any enabled user with a live session (sign-out, password change, TOTP enrolment).
 * - role: at least that role; admins must have passed their second factor; a user whose password
 *   is a one-time one must change it first. With `dataset`, the `:id` path parameter names a
 *   dataset the user needs a grant for (admins need none); an unknown and an ungranted dataset
 *   answer the same 404, so ids never leak.
 * - signature: the handler checks a signed URL itself (montage pages).
 */
export type Policy =
  { access: 'public' } | { access: 'signed-in' } | { access: 'role'; role: Role; dataset?: true } | { access: 'signature' };

export type Method = 'GET' | 'POST' | 'PATCH' | 'PUT' | 'DELETE';

/**
 * What a route answers on success: a JSON schema from contracts/api (the answer is built through
 * it, so only its fields leave), or a non-JSON body (CSV, montage bytes, no content), or a
 * WebSocket (the live room).
 */
export type Answer = z.ZodType | 'csv' | 'bytes' | 'empty' | 'socket';

/** What a request carries: a JSON body parsed by this schema, or the one binary body (an upload's object, which its route checks itself). */
export type BodySpec = z.ZodType | 'bytes';

/** A query parsed by this schema; a query it refuses answers 400 with `refusal` (what a valid one looks like). */
export interface QuerySpec<Q extends z.ZodType = z.ZodType> {
  schema: Q;
  refusal: string;
}

/** A route as the table records it: both sides of its contract, and who may call it. */
export interface RouteSpec {
  method: Method;
  path: string;
  policy: Policy;
  body?: BodySpec;
  query?: QuerySpec;
  answer: Answer;
}

/** Every route defined, with its policy, request and answer: the source of truth for the authorisation and contract tests. */
export const ROUTES: RouteSpec[] = [];

/** Answers with a JSON body built by the route's schema (unknown fields dropped, a wrong one a 500). */
export type Send<S extends z.ZodType> = (body: z.input<S>, status?: ContentfulStatusCode) => Response;

/**
 * What a handler is given beside the context: `send` for a JSON answer, and the request's body and
 * query parsed by the route's schemas. Both are read when the handler asks, so a route that
 * answers 404 or 403 before it looks at the body still does.
 */
export interface RouteIo<A extends Answer, B extends BodySpec | undefined, Q extends z.ZodType | undefined> {
  send: A extends z.ZodType ? Send<A> : never;
  readBody: B extends z.ZodType ? () => Promise<z.infer<B>> : never;
  readQuery: Q extends z.ZodType ? () => z.infer<Q> : never;
}

/** A route's handler, typed by its answer, body and query schemas (a handler kept apart from its router names its own). */
export type RouteHandler<A extends Answer, B extends BodySpec | undefined = undefined, Q extends z.ZodType | undefined = undefined> = (
  c: Context<AppEnv>,
  io: RouteIo<A, B, Q>,
) => Promise<Response> | Response;

/** Defines a route with its policy, its request's schemas and its answer's; the only way routes are added to the app. */
export function define<A extends Answer, B extends BodySpec | undefined = undefined, Q extends z.ZodType | undefined = undefined>(
  app: Hono<AppEnv>,
  method: Method,
  path: string,
  spec: { policy: Policy; body?: B; query?: QuerySpec<NonNullable<Q>>; answer: A },
  handler: RouteHandler<A, B, Q>,
): void {
  const { policy, body, query, answer } = spec;
  ROUTES.push({ method, path, policy, answer, ...(body ? { body } : {}), ...(query ? { query } : {}) });
  app.on(method, path, authorize(policy), (c) => {
    const io = {
      send:
        typeof answer === 'string'
          ? undefined
          : (value: unknown, status: ContentfulStatusCode = 200) => c.json(answer.parse(value) as object, status),
      readBody: body && body !== 'bytes' ? () => readJson(c, body) : undefined,
      readQuery: query
        ? () => {
            const parsed = query.schema.safeParse(c.req.query());
            if (!parsed.success) throw new ApiError(400, 'invalid_request', query.refusal);
            return parsed.data;
          }
        : undefined,
    };
    return handler(c, io as unknown as RouteIo<A, B, Q>);
  });
}

/** Refuses to run an app that has a route no policy covers (deny by default). */
export function assertEveryRouteHasPolicy(app: Hono<AppEnv>): void {
  const declared = new Set(ROUTES.map((r) => `${r.method} ${r.path}`));
  for (const route of app.routes) {
    if (route.method === 'ALL') continue;
    if (!declared.has(`${route.method} ${route.path}`)) throw new Error(`route ${route.method} ${route.path} has no policy`);
  }
}

/** The dataset rule on datasetAccess's answer: the dataset exists, and the user holds a grant on it or is an admin with their second factor. */
export function mayReadDataset(access: { present: boolean; granted: boolean }, role: Role, mfa: boolean): boolean {
  return access.present && ((role === 'admin' && mfa) || access.granted);
}

/** May this session's user see this dataset? Admins (with their second factor) see all. One query. */
export async function canSeeDataset(db: D1Database, session: Session, datasetId: string): Promise<boolean> {
  return mayReadDataset(await datasetAccess(db, datasetId, session.user.id), session.user.role, session.mfa);
}

/** The longest target a denied request writes into the audit log. */
export const MAX_AUDIT_TARGET = 200;

async function deny(c: Context<AppEnv>, session: Session, code: string, message: string, reason: string): Promise<never> {
  // The path is the caller's text: cut to a size an audit row should hold.
  const target = `${c.req.method} ${new URL(c.req.url).pathname}`.slice(0, MAX_AUDIT_TARGET);
  await auditDenial(c.env.DB, { actorId: session.user.id, action: 'access.denied', target, detail: { reason } });
  throw new ApiError(403, code, message);
}

function authorize(policy: Policy): MiddlewareHandler<AppEnv> {
  return async (c, next) => {
    if (policy.access === 'public' || policy.access === 'signature') return next();
    const session = await loadSession(c);
    if (!session) throw new ApiError(401, 'unauthenticated', 'Sign in first.');
    c.set('session', session);
    if (policy.access === 'role') {
      const { user } = session;
      if (user.role === 'admin' && !session.mfa) {
        await deny(
          c,
          session,
          'second_factor_required',
          'Set up your authenticator app to use admin rights.',
          'admin without second factor',
        );
      }
      if (!atLeast(user.role, policy.role)) await deny(c, session, 'forbidden', 'Your role does not allow this.', `needs ${policy.role}`);
      if (user.must_change_password)
        await deny(c, session, 'password_change_required', 'Choose a new password first.', 'one-time password');
      if (policy.dataset) {
        const id = c.req.param('id') ?? '';
        if (!(await canSeeDataset(c.env.DB, session, id))) {
          await auditDenial(c.env.DB, {
            actorId: user.id,
            action: 'access.denied',
            target: `dataset ${id.slice(0, 64)}`,
            detail: { reason: 'no grant or no such dataset' },
          });
          throw new ApiError(404, 'not_found', 'No such dataset.');
        }
      }
    }
    return next();
  };
}
