import type { Context, Hono, MiddlewareHandler } from 'hono';
import type { ContentfulStatusCode } from 'hono/utils/http-status';
import type { z } from 'zod';
import type { Role } from '../../../contracts/api/users';
import type { AppEnv } from '../app-env';
import { audit } from '../db/audit';
import { datasetAccess } from '../db/grants';
import { ApiError } from '../errors';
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

export interface RouteSpec {
  method: Method;
  path: string;
  policy: Policy;
  answer: Answer;
}

/** Every route defined, with its policy and answer: the source of truth for the authorisation and contract tests. */
export const ROUTES: RouteSpec[] = [];

/** Answers with a JSON body built by the route's schema (unknown fields dropped, a wrong one a 500). */
export type Send<S extends z.ZodType> = (body: z.input<S>, status?: ContentfulStatusCode) => Response;

type Handler<A extends Answer> = (c: Context<AppEnv>, send: A extends z.ZodType ? Send<A> : never) => Promise<Response> | Response;

/** Defines a route with its policy and its answer; the only way routes are added to the app. */
export function define<A extends Answer>(
  app: Hono<AppEnv>,
  method: Method,
  path: string,
  policy: Policy,
  answer: A,
  handler: Handler<A>,
): void {
  ROUTES.push({ method, path, policy, answer });
  app.on(method, path, authorize(policy), (c) => {
    const send =
      typeof answer === 'string'
        ? undefined
        : (body: unknown, status: ContentfulStatusCode = 200) => c.json(answer.parse(body) as object, status);
    return handler(c, send as never);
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

/** May this session's user see this dataset? Admins (with their second factor) see all. One query. */
export async function canSeeDataset(db: D1Database, session: Session, datasetId: string): Promise<boolean> {
  const { present, granted } = await datasetAccess(db, datasetId, session.user.id);
  if (!present) return false;
  return (session.user.role === 'admin' && session.mfa) || granted;
}

/** The longest target a denied request writes into the audit log. */
export const MAX_AUDIT_TARGET = 200;

async function deny(c: Context<AppEnv>, session: Session, code: string, message: string, reason: string): Promise<never> {
  // The path is the caller's text: cut to a size an audit row should hold.
  const target = `${c.req.method} ${new URL(c.req.url).pathname}`.slice(0, MAX_AUDIT_TARGET);
  await audit(c.env.DB, { actorId: session.user.id, action: 'access.denied', target, outcome: 'denied', detail: { reason } });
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
          await audit(c.env.DB, {
            actorId: user.id,
            action: 'access.denied',
            target: `dataset ${id.slice(0, 64)}`,
            outcome: 'denied',
            detail: { reason: 'no grant or no such dataset' },
          });
          throw new ApiError(404, 'not_found', 'No such dataset.');
        }
      }
    }
    return next();
  };
}
