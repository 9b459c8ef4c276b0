import { Hono } from 'hono';
import type { AppEnv } from './app-env';
import { assertEveryRouteHasPolicy } from './auth/policy';
import { onError, onNotFound } from './errors';
import { requestGuards } from './http/guards';
import { adminDataRoutes } from './routes/admin-data';
import { adminUserRoutes } from './routes/admin-users';
import { groupRoutes } from './routes/groups';
import { uploadRoutes } from './routes/uploads';
import { adminPageRoutes } from './routes/admin-page';
import { datasetRoutes } from './routes/datasets';
import { feedbackRoutes } from './routes/feedback';
import { healthRoutes } from './routes/health';
import { markRoutes } from './routes/marks';
import { verdictRoutes } from './routes/verdicts';
import { montageRoutes } from './routes/montages';
import { roomRoutes } from './routes/room';
import { profileRoutes } from './routes/profile';
import { sessionRoutes } from './routes/session';
import { securityHeaders } from './http/security-headers';
import { housekeep } from './housekeeping';

/**
 * The Tessera Worker. Static pages are served by the assets layer before this runs; the Worker
 * handles `/api/*`, `/montages/*` and the admin page (wrangler.toml `run_worker_first`). Every route is defined
 * with its access policy (auth/policy.ts); the app refuses to start if one lacks it.
 */
export const app = new Hono<AppEnv>();

app.use('*', securityHeaders());
app.use('/api/*', ...requestGuards());
healthRoutes(app);
sessionRoutes(app);
profileRoutes(app);
datasetRoutes(app);
feedbackRoutes(app);
markRoutes(app);
verdictRoutes(app);
roomRoutes(app);
montageRoutes(app);
adminUserRoutes(app);
adminDataRoutes(app);
uploadRoutes(app);
groupRoutes(app);
adminPageRoutes(app);
app.notFound(onNotFound);
app.onError(onError);
assertEveryRouteHasPolicy(app);

/** Hourly (wrangler.toml `crons`): housekeeping.ts. */
export async function scheduled(_controller: ScheduledController, env: Env): Promise<void> {
  await housekeep(env);
}

export default { fetch: app.fetch, scheduled } satisfies ExportedHandler<Env>;
export { ReadingRoom } from './room/reading-room';
