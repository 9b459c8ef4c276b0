import type { FeedbackEntry, FeedbackPage } from '../../../contracts/api/feedback';
import { api, ApiFailure } from '../ui/api';

export type { FeedbackEntry } from '../../../contracts/api/feedback';

/**
 * Folds a page read after the cursor into what is known: in seq order, each entry once. When the
 * result does not match the server's total, something was deleted (or a page was missed), and the
 * caller starts again from 0.
 */
export function mergeFeedback(known: readonly FeedbackEntry[], page: FeedbackPage): { entries: FeedbackEntry[]; reload: boolean } {
  const byId = new Map(known.map((e) => [e.id, e]));
  for (const e of page.entries) byId.set(e.id, e);
  const entries = [...byId.values()].sort((a, b) => a.seq - b.seq);
  return { entries, reload: !page.more && entries.length !== page.total };
}

export const POLL_MS = 2000;
const BACKOFF_MS = 5000;

export interface FeedbackFeed {
  entries(): readonly FeedbackEntry[];
  /** Reads what is new now (after a submit, say), then keeps polling. */
  refresh(): Promise<void>;
  stop(): void;
}

/**
 * Live feedback for a dataset: reads everything, then polls after its cursor every POLL_MS, so a new
 * entry shows within a few seconds in every open page, with no duplicates and no gaps. A failed
 * poll waits longer and says so through onError, and the first good poll after it calls
 * onError(null) (only then: the page's own messages, say "Deleted …", stay up); polling pauses
 * while the page is hidden.
 */
export function createFeedbackFeed(
  datasetId: string,
  onUpdate: (entries: readonly FeedbackEntry[]) => void,
  onError: (message: string | null) => void = () => undefined,
): FeedbackFeed {
  let entries: FeedbackEntry[] = [];
  let cursor = 0;
  let timer: ReturnType<typeof setTimeout> | undefined;
  let running: Promise<void> | null = null;
  let stopped = false;
  let failing = false;
  const base = `/api/datasets/${encodeURIComponent(datasetId)}/feedback`;

  let loaded = false;
  const readAll = async () => {
    let changed = !loaded;
    let reloads = 0;
    for (;;) {
      const page = await api<FeedbackPage>('GET', `${base}?after=${cursor}&limit=500`);
      const merged = mergeFeedback(entries, page);
      if (merged.reload && reloads++ < 2) {
        entries = [];
        cursor = 0;
        changed = true;
        continue;
      }
      changed ||= page.entries.length > 0;
      entries = merged.entries;
      cursor = page.cursor;
      if (!page.more) break;
    }
    loaded = true;
    if (changed) onUpdate(entries);
  };
  const schedule = (ms: number) => {
    clearTimeout(timer);
    if (!stopped) timer = setTimeout(() => void poll(), ms);
  };
  const poll = (): Promise<void> => {
    running ??= readAll()
      .then(() => {
        if (failing) onError(null);
        failing = false;
        schedule(document.hidden ? POLL_MS * 5 : POLL_MS);
      })
      .catch((err: unknown) => {
        failing = true;
        onError(
          err instanceof ApiFailure && err.status === 401
            ? 'Your session ended: sign in again to see new feedback.'
            : 'New feedback could not be read; trying again.',
        );
        schedule(BACKOFF_MS);
      })
      .finally(() => {
        running = null;
      });
    return running;
  };
  const onVisible = () => {
    if (!document.hidden) void poll();
  };
  document.addEventListener('visibilitychange', onVisible);
  const first = poll();
  return {
    entries: () => entries,
    refresh: async () => {
      await first;
      await running;
      await poll();
    },
    stop() {
      stopped = true;
      clearTimeout(timer);
      document.removeEventListener('visibilitychange', onVisible);
    },
  };
}
