import type { MiddlewareHandler } from 'hono';
import { SECURITY_HEADERS } from '../../../contracts/security-headers';

/** Middleware: security headers on every Worker response; API answers are never cached. */
export function securityHeaders(): MiddlewareHandler {
  return async (c, next) => {
    await next();
    for (const [name, value] of Object.entries(SECURITY_HEADERS)) {
      c.res.headers.set(name, value);
    }
    if (new URL(c.req.url).pathname.startsWith('/api/')) {
      c.res.headers.set('Cache-Control', 'no-store');
    }
  };
}
