// bench:live's readers, in a worker thread of their own (live.ts starts several): each reader's
// session, WebSocket and cursor, as the viewer keeps them. The timing of what arrives happens here,
// off the thread that posts the marks, so the figure is the server's and not the client's event loop.
// Times are absolute (performance.timeOrigin + now, ms), comparable across threads.
import { parentPort, workerData } from 'node:worker_threads';
import WebSocket from 'ws';
import type { MarksPage } from '../../contracts/api/marks';
import type { RoomMarksMessage } from '../../contracts/api/room';
import { MARKS_POLL_MS, pushedChange } from '../../site/src/viewer/marks-sync';

/** What a thread is given: the server and its readers' session cookies. */
export interface ReadersSetup {
  origin: string;
  datasetId: string;
  cookies: string[];
}

/** What the main thread asks: open the sockets (and catch up), poll instead, stop, drop one reader's socket, or say what arrived. */
export type ReadersCommand = { id: number; do: 'open' | 'poll' | 'quiet' | 'count' | 'report' | 'drop' | 'close' };

/** Per reader, each label it received: when it first arrived (absolute ms) and how many times. */
export type ReadersReport = Array<Array<[label: string, firstAt: number, times: number]>>;

/** What a thread counts as it goes (summed over its readers by the main thread). */
export interface ReadersCounters {
  readRetries: number;
  readsGivenUp: number;
  reconnects: number;
}

interface Reader {
  cookie: string;
  cursor: number;
  received: Map<string, [number, number]>;
  inFlight: boolean;
  again: boolean;
  socket?: WebSocket;
  timer?: ReturnType<typeof setInterval>;
}

const now = () => performance.timeOrigin + performance.now();

/** `attempt` tried up to five times, 250 ms × n apart, as a page tries again; `onRetry` counts each retry. */
export async function retried<T>(attempt: () => Promise<T>, onRetry: () => void): Promise<T> {
  for (let n = 1; ; n++) {
    try {
      return await attempt();
    } catch (err) {
      if (n >= 5) throw err;
      onRetry();
      await new Promise((resolve) => setTimeout(resolve, 250 * n));
    }
  }
}

function startReaders({ origin, datasetId, cookies }: ReadersSetup) {
  const counters: ReadersCounters = { readRetries: 0, readsGivenUp: 0, reconnects: 0 };
  let closing = false;
  const readers: Reader[] = cookies.map((cookie) => ({ cookie, cursor: 0, received: new Map(), inFlight: false, again: false }));
  // A read's page is merged as the page's mark store merges it (by id: a mark already held is not
  // taken again; a read begun before a push can hold what the push brought). A push that brings a
  // mark already held counts it twice: the room sent it again.
  const receive = (reader: Reader, marks: ReadonlyArray<{ label: string }>, via: 'push' | 'read') => {
    const at = now();
    for (const m of marks) {
      const seen = reader.received.get(m.label);
      if (seen && via === 'push') seen[1]++;
      else if (!seen) reader.received.set(m.label, [at, 1]);
    }
  };
  /** One read of the marks after the reader's cursor (a dropped connection, a timeout or a 5xx tried again); null when the server does not answer. */
  const readMarks = (reader: Reader): Promise<MarksPage | null> =>
    retried(
      async () => {
        const response = await fetch(`${origin}/api/datasets/${datasetId}/marks?after=${reader.cursor}`, {
          headers: { Cookie: reader.cookie },
          signal: AbortSignal.timeout(30_000),
        });
        if (!response.ok) throw new Error(`HTTP ${response.status}`);
        return (await response.json()) as MarksPage;
      },
      () => counters.readRetries++,
    ).catch(() => {
      counters.readsGivenUp++;
      return null;
    });
  const catchUp = async (reader: Reader): Promise<void> => {
    // One request at a time per reader; a nudge during one asks again after it (as the page does).
    if (reader.inFlight) {
      reader.again = true;
      return;
    }
    reader.inFlight = true;
    try {
      do {
        reader.again = false;
        const page = await readMarks(reader);
        if (!page) break;
        receive(reader, page.marks, 'read');
        reader.cursor = Math.max(reader.cursor, page.cursor);
      } while (reader.again);
    } finally {
      reader.inFlight = false;
    }
  };
  // A reader's socket, opened again (and caught up by the cursor) if it closes, as the page does.
  const open = (r: Reader): Promise<void> =>
    new Promise<void>((resolve, reject) => {
      const ws = new WebSocket(`${origin.replace(/^http/, 'ws')}/api/datasets/${datasetId}/room`, {
        headers: { Cookie: r.cookie, Origin: origin },
      });
      ws.on('open', () => resolve());
      ws.on('error', reject);
      ws.on('close', () => {
        if (closing) return;
        counters.reconnects++;
        setTimeout(
          () =>
            void open(r).then(
              () => catchUp(r),
              () => undefined,
            ),
          200,
        );
      });
      ws.on('message', (data) => {
        const m = JSON.parse(String(data)) as RoomMarksMessage | { type: 'other' };
        if (m.type !== 'marks') return;
        // As the page does: a push that follows what the reader has is applied; a gap is asked for.
        const next = pushedChange(r.cursor, m);
        if (next === 'gap') void catchUp(r);
        if (next !== 'apply') return;
        receive(r, m.marks, 'push');
        r.cursor = m.cursor;
      });
      r.socket = ws;
    });
  const closeAll = () => {
    closing = true;
    for (const r of readers) {
      clearInterval(r.timer);
      r.socket?.terminate();
    }
  };
  return {
    counters,
    async run(command: ReadersCommand['do']): Promise<unknown> {
      switch (command) {
        case 'open':
          await Promise.all(readers.map((r) => catchUp(r)));
          // A socket the dev server drops as it opens (a 503 from its proxy) is opened again, as the page does.
          await Promise.all(
            readers.map((r) =>
              retried(
                () => open(r),
                () => counters.reconnects++,
              ),
            ),
          );
          return null;
        case 'poll':
          // The baseline: polling every MARKS_POLL_MS, as the pages do without the room.
          closeAll();
          for (const r of readers) r.timer = setInterval(() => void catchUp(r), MARKS_POLL_MS);
          return null;
        case 'quiet':
          for (const r of readers) clearInterval(r.timer);
          return null;
        case 'drop': {
          // A connection lost under the reader (no close handshake): it opens again and catches up by its cursor.
          const open = readers.filter((r) => r.socket?.readyState === WebSocket.OPEN);
          open[Math.floor(Math.random() * open.length)]?.socket?.terminate();
          return null;
        }
        case 'count':
          return readers.map((r) => r.received.size);
        case 'report':
          return { readers: readers.map((r) => [...r.received].map(([label, [at, times]]) => [label, at, times])), counters };
        case 'close':
          closeAll();
          return null;
      }
    },
  };
}

if (parentPort && workerData) {
  const port = parentPort;
  const readers = startReaders(workerData as ReadersSetup);
  port.postMessage({ ready: true });
  port.on('message', (command: ReadersCommand) => {
    readers.run(command.do).then(
      (out) => port.postMessage({ id: command.id, out }),
      (err: unknown) => port.postMessage({ id: command.id, error: String((err as Error)?.message ?? err) }),
    );
  });
}
