import { Hono } from 'hono';
import type { AppEnv } from './app-env';
import { assertEveryRouteHasPolicy } from './auth/policy';
import { onError, onNotFound } from './errors';
import { requestGuards } from './http/guards';
import { adminDataRoutes } from './routes/admin-data';
import { adminUserRoutes } from './routes/admin-users';
import { datasetRoutes } from './routes/datasets';
import { feedbackRoutes } from './routes/feedback';
import { healthRoutes } from './routes/health';
import { montageRoutes } from './routes/montages';
import { sessionRoutes } from './routes/session';
import { securityHeaders } from './http/security-headers';

/**
 * The Tessera Worker. Static pages are served by the assets layer before this runs; the Worker
 * handles `/api/*` and `/montages/*` (wrangler.toml `run_worker_first`). Every route is defined
 * with its access policy (auth/policy.ts); the app refuses to start if one lacks it.
 */
const app = new Hono<AppEnv>();

app.use('*', securityHeaders());
app.use('/api/*', ...requestGuards());
healthRoutes(app);
sessionRoutes(app);
datasetRoutes(app);
feedbackRoutes(app);
montageRoutes(app);
adminUserRoutes(app);
adminDataRoutes(app);
app.notFound(onNotFound);
app.onError(onError);
assertEveryRouteHasPolicy(app);

export default app;
