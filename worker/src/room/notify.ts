import type { RoomChange } from '../../../contracts/api/room';
import type { Context } from 'hono';
import type { AppEnv } from '../app-env';
import { previousEvent, type MarkRow } from '../db/marks';

/** The reading room of a dataset: one Durable Object per dataset id. */
export const roomOf = (env: Env, datasetId: string) => env.ROOM.getByName(datasetId);

/**
 * Tells a dataset's room that marks or feedback changed. Called after the change is committed to
 * D1, so whoever hears of it finds it when they ask; not awaited by the answer (a room that cannot
 * be reached costs the caller nothing, and clients still catch up by their cursor).
 */
export function tellRoom(c: Context<AppEnv>, datasetId: string, what: RoomChange): void {
  c.executionCtx.waitUntil(
    roomOf(c.env, datasetId)
      .changed(what)
      .catch(() => 0),
  );
}

/**
 * Pushes a committed change of marks to the room: the rows as they are now (or the id gone) at the
 * event `seq`, with the dataset's event before it, so a reader can tell whether it missed one.
 */
export function pushMarks(c: Context<AppEnv>, datasetId: string, seq: number, change: { rows: MarkRow[]; deleted: string[] }): void {
  c.executionCtx.waitUntil(
    previousEvent(c.env.DB, datasetId, seq)
      .then((after) => roomOf(c.env, datasetId).marksChanged({ after, cursor: seq, ...change }))
      .catch(() => 0),
  );
}
