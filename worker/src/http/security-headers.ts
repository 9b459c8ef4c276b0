import type { MiddlewareHandler } from 'hono';
import { parsePacsOrigins } from '../../../contracts/pacs';
import { ADMIN_PAGE_PATHS, contentSecurityPolicy, SECURITY_HEADERS } from '../../../contracts/security-headers';
import type { AppEnv } from '../app-env';

/**
 * Middleware: security headers on every Worker response; API answers are never cached. The admin
 * page's CSP also lets it connect to the deployment's PACS origins (PACS_ORIGINS), and no other.
 */
export function securityHeaders(): MiddlewareHandler<AppEnv> {
  return async (c, next) => {
    await next();
    // A WebSocket upgrade's answer comes from the room as it is (its headers cannot change).
    if (c.res.status === 101) return;
    for (const [name, value] of Object.entries(SECURITY_HEADERS)) {
      c.res.headers.set(name, value);
    }
    const path = new URL(c.req.url).pathname;
    if (ADMIN_PAGE_PATHS.includes(path))
      c.res.headers.set('Content-Security-Policy', contentSecurityPolicy(parsePacsOrigins(c.env.PACS_ORIGINS)));
    if (path.startsWith('/api/')) {
      c.res.headers.set('Cache-Control', 'no-store');
    }
  };
}
