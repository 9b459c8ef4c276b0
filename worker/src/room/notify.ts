import type { RoomChange } from '../../../contracts/api/room';
import type { Context } from 'hono';
import type { AppEnv } from '../app-env';
import type { EventPlace, MarkRow } from '../db/marks';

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
 * Pushes a committed change of marks to the room: the rows as they are now (or the id gone) at its
 * event (`place.cursor`), with the dataset's event before it (`place.after`), so a reader can tell
 * whether it missed one. Both come back from the event's insert, in the change's own batch (db/marks.ts eventStatement).
 */
export function pushMarks(c: Context<AppEnv>, datasetId: string, place: EventPlace, change: { rows: MarkRow[]; deleted: string[] }): void {
  c.executionCtx.waitUntil(
    roomOf(c.env, datasetId)
      .marksChanged({ ...place, ...change })
      .catch(() => 0),
  );
}
