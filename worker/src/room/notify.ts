import type { Context } from 'hono';
import type { AppEnv } from '../app-env';

/** The reading room of a dataset: one Durable Object per dataset id. */
export const roomOf = (env: Env, datasetId: string) => env.ROOM.getByName(datasetId);

/**
 * Tells a dataset's room that marks or feedback changed. Called after the change is committed to
 * D1, so whoever hears of it finds it when they ask; not awaited by the answer (a room that cannot
 * be reached costs the caller nothing, and clients still catch up by their cursor).
 */
export function tellRoom(c: Context<AppEnv>, datasetId: string, what: 'marks' | 'feedback'): void {
  c.executionCtx.waitUntil(
    roomOf(c.env, datasetId)
      .changed(what)
      .catch(() => 0),
  );
}
