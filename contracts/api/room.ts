import { z } from 'zod';
import { MAX_VIEW_STATE_LENGTH } from '../view-state';
import type { Mark } from './marks';

/**
 * The live reading room of a dataset: one WebSocket per open viewer or sheet
 * (`GET /api/datasets/:id/room`). The room carries only what every reader in it may read: the
 * marks changed (pushed, each reader's own `mine`), that feedback changed (each client then asks the
 * API after its own cursor, with its own rights: viewers see no contact details), who is here, and
 * the presenter's view to those who follow.
 */

/** The largest message a client may send, in bytes (a view state and its envelope). */
export const MAX_ROOM_MESSAGE = 8 * 1024;
/** Sockets one account may hold open in one room (tabs, a reload's old socket): more are refused (429), so one reader cannot flood the room. */
export const MAX_SOCKETS_PER_USER = 8;

/** Messages a socket may send in a window before it is closed. */
export const ROOM_RATE = { messages: 120, windowMs: 10_000 } as const;

/** What a client says. */
export const RoomClientMessage = z.discriminatedUnion('type', [
  /** Start or stop presenting. */
  z.object({ type: z.literal('present'), on: z.boolean() }),
  /** Follow a presenter (their socket id), or stop (null). */
  z.object({ type: z.literal('follow'), presenter: z.string().max(64).nullable() }),
  /** The presenter's view now (serialised view state); relayed to followers only. */
  z.object({ type: z.literal('view'), view: z.string().min(1).max(MAX_VIEW_STATE_LENGTH) }),
  /** Keep-alive. */
  z.object({ type: z.literal('ping') }),
]);
export type RoomClientMessage = z.infer<typeof RoomClientMessage>;

export interface RoomPerson {
  /** This socket's id (a person with two tabs is here twice). */
  id: string;
  username: string;
  colour: string;
  presenting: boolean;
  /** The presenter this one follows (their socket id), or null. */
  following: string | null;
}

/**
 * A change of marks, pushed: the marks as they are now (each reader's own `mine`) and the ids gone,
 * at `cursor`, the dataset's event that follows `after`. A reader whose cursor is at least `after`
 * has everything before it and applies this at once; one that is behind asks the API by its cursor.
 */
export interface RoomMarksMessage {
  type: 'marks';
  after: number;
  cursor: number;
  marks: Mark[];
  deleted: string[];
}

/** What a "changed" nudge names: the page asks the API for it again (by its cursor where it has one). */
export type RoomChange = 'marks' | 'feedback' | 'verdicts';

/** What the room says. */
export type RoomServerMessage =
  | RoomMarksMessage
  | { type: 'welcome'; you: string }
  | { type: 'presence'; people: RoomPerson[] }
  | { type: 'changed'; what: RoomChange }
  | { type: 'view'; from: string; view: string }
  | { type: 'pong' }
  | { type: 'refused'; reason: string };
