import type { MiddlewareHandler } from 'hono';
import { SECURITY_HEADERS } from '../../../contracts/security-headers';

/** Middleware: security headers on every Worker response; API answers are never cached. */
export function securityHeaders(): MiddlewareHandler {
  return async (c, next) => {
    await next();
    // A WebSocket upgrade's answer comes from the room as it is (its headers cannot change).
    if (c.res.status === 101) return;
    for (const [name, value] of Object.entries(SECURITY_HEADERS)) {
      c.res.headers.set(name, value);
    }
    if (new URL(c.req.url).pathname.startsWith('/api/')) {
      c.res.headers.set('Cache-Control', 'no-store');
    }
  };
}
