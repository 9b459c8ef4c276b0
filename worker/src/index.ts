import { Hono } from 'hono';
import type { AppEnv } from './app-env';
import { onError, onNotFound } from './errors';
import { health } from './routes/health';
import { securityHeaders } from './security-headers';

/**
 * The Tessera Worker. Static pages are served by the assets layer before this runs; the Worker
 * handles `/api/*` and `/montages/*` (wrangler.toml `run_worker_first`).
 */
const app = new Hono<AppEnv>();

app.use('*', securityHeaders());
app.route('/api/health', health);
app.notFound(onNotFound);
app.onError(onError);

export default app;
