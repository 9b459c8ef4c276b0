/**
 * How a reader's copy of the marks follows the server: the cursor it has read up to, pages of what
 * changed after it, and changes the live room pushes. Pure; the panel and the live benchmark share it.
 */
import type { Mark, MarksPage } from '../../../contracts/api/marks';
import type { RoomMarksMessage } from '../../../contracts/api/room';

/** How often the marks are asked for what changed (until the live room pushes them). */
export const MARKS_POLL_MS = 2000;

/**
 * What to do with a pushed change at a reader's cursor: nothing when it is not newer ('stale'),
 * apply it when the reader has everything before it ('apply'), else ask by the cursor ('gap').
 */
export function pushedChange(cursor: number, change: Pick<RoomMarksMessage, 'after' | 'cursor'>): 'stale' | 'apply' | 'gap' {
  if (change.cursor <= cursor) return 'stale';
  return cursor >= change.after ? 'apply' : 'gap';
}

/** The marks a reader holds, by id, and the cursor they are current to. */
export interface MarkStore {
  readonly marks: Map<string, Mark>;
  readonly cursor: number;
  /** Applies a page of changes; true when it changed anything. */
  apply(page: MarksPage): boolean;
  /** The marks in the order they were made. */
  sorted(): Mark[];
}

export function createMarkStore(): MarkStore {
  const marks = new Map<string, Mark>();
  let cursor = 0;
  return {
    marks,
    get cursor() {
      return cursor;
    },
    apply(page) {
      for (const m of page.marks) marks.set(m.id, m);
      for (const id of page.deleted) marks.delete(id);
      cursor = Math.max(cursor, page.cursor);
      return page.marks.length > 0 || page.deleted.length > 0;
    },
    sorted: () => [...marks.values()].sort((a, b) => a.createdAt - b.createdAt || a.id.localeCompare(b.id)),
  };
}
