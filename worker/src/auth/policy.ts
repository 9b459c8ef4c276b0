import type { Context, Hono, MiddlewareHandler } from 'hono';
import type { AppEnv } from '../app-env';
import { audit } from '../audit';
import { ApiError } from '../errors';
import { atLeast, type Role } from './roles';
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
  | { access: 'public' }
  | { access: 'signed-in' }
  | { access: 'role'; role: Role; dataset?: true }
  | { access: 'signature' };

export type Method = 'GET' | 'POST' | 'PATCH' | 'PUT' | 'DELETE';

export interface RouteSpec {
  method: Method;
  path: string;
  policy: Policy;
}

/** Every route defined, with its policy: the source of truth for the authorisation tests. */
export const ROUTES: RouteSpec[] = [];

type Handler = (c: Context<AppEnv>) => Promise<Response> | Response;

/** Defines a route with its policy; the only way routes are added to the app. */
export function define(app: Hono<AppEnv>, method: Method, path: string, policy: Policy, handler: Handler): void {
  ROUTES.push({ method, path, policy });
  app.on(method, path, authorize(policy), handler);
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
  const row = await db
    .prepare('SELECT EXISTS (SELECT 1 FROM datasets WHERE id = ?1) AS present, EXISTS (SELECT 1 FROM dataset_grants WHERE dataset_id = ?1 AND user_id = ?2) AS granted')
    .bind(datasetId, session.user.id)
    .first<{ present: number; granted: number }>();
  if (!row?.present) return false;
  return (session.user.role === 'admin' && session.mfa) || row.granted === 1;
}

async function deny(c: Context<AppEnv>, session: Session, code: string, message: string, reason: string): Promise<never> {
  await audit(c.env.DB, { actorId: session.user.id, action: 'access.denied', target: `${c.req.method} ${new URL(c.req.url).pathname}`, outcome: 'denied', detail: { reason } });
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
        await deny(c, session, 'second_factor_required', 'Set up your authenticator app to use admin rights.', 'admin without second factor');
      }
      if (!atLeast(user.role, policy.role)) await deny(c, session, 'forbidden', 'Your role does not allow this.', `needs ${policy.role}`);
      if (user.must_change_password) await deny(c, session, 'password_change_required', 'Choose a new password first.', 'one-time password');
      if (policy.dataset) {
        const id = c.req.param('id') ?? '';
        if (!(await canSeeDataset(c.env.DB, session, id))) {
          await audit(c.env.DB, { actorId: user.id, action: 'access.denied', target: `dataset ${id.slice(0, 64)}`, outcome: 'denied', detail: { reason: 'no grant or no such dataset' } });
          throw new ApiError(404, 'not_found', 'No such dataset.');
        }
      }
    }
    return next();
  };
}
