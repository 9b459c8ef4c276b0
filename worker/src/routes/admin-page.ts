import type { Hono } from 'hono';
import { PacsAnswer } from '../../../contracts/api/pacs';
import { parsePacsOrigins } from '../../../contracts/pacs';
import type { AppEnv } from '../app-env';
import { define } from '../auth/policy';

/**
 * The admin page, served through the Worker so that its CSP can name the deployment's PACS origins
 * (security-headers.ts), and the list of those origins for its "Import from PACS".
 */
export function adminPageRoutes(app: Hono<AppEnv>): void {
  for (const path of ['/admin', '/admin/'])
    define(app, 'GET', path, { policy: { access: 'public' }, answer: 'bytes' }, async (c) => {
      const asset = await c.env.ASSETS.fetch(new Request(new URL('/admin/', c.req.url), { headers: c.req.raw.headers }));
      return new Response(asset.body, asset);
    });
  define(app, 'GET', '/api/admin/pacs', { policy: { access: 'role', role: 'admin' }, answer: PacsAnswer }, async (c, { send }) =>
    send({ origins: parsePacsOrigins(c.env.PACS_ORIGINS) }),
  );
}
