import type { Hono } from 'hono';
import { HealthAnswer } from '../../../contracts/api/health';
import type { AppEnv } from '../app-env';
import { define } from '../auth/policy';
import { probeD1, probeR2 } from '../db/health';

/** `GET /api/health`: probes D1 and R2 for real; 200 when both answer, 503 otherwise. */
export function healthRoutes(app: Hono<AppEnv>): void {
  define(app, 'GET', '/api/health', { policy: { access: 'public' }, answer: HealthAnswer }, async (c, { send }) => {
    const [d1, r2] = await Promise.all([probeD1(c.env.DB), probeR2(c.env.MONTAGES)]);
    const ok = d1.ok && r2.ok;
    return send({ status: ok ? 'ok' : 'degraded', d1, r2 }, ok ? 200 : 503);
  });
}
