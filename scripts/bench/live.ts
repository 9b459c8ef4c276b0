// npm run bench:live -- [--clients 50] [--marks 1000] [--rate 20] [--json]
// Against `wrangler dev` on loopback with a fresh local D1: `clients` readers join one dataset's
// reading room (each its own session and WebSocket) while authors post `marks` at a steady `rate`
// a second. The room pushes each change; a reader applies it when it follows what the reader has,
// and asks the API by its cursor when one is missing (as the viewer does).
// Printed: per mark, the time from the start of its POST until every reader has it (p50, p99),
// the same per reader, and the (reader, mark) pairs lost (never received) and duplicated (received
// twice): both must be 0. The baseline, in the same run: the same readers polling every 2 s as the
// pages do without the room, for a quarter of the marks.
import WebSocket from 'ws';
import { MAX_MARKS_PER_USER, type MarksPage } from '../../contracts/api/marks';
import { MAX_SOCKETS_PER_USER, type RoomMarksMessage } from '../../contracts/api/room';
import { MARKS_POLL_MS, pushedChange } from '../../site/src/viewer/marks-sync';
import { percentile, startBenchServer, type BenchServer } from './bench-server';
import { defineCli, integerOption, parseToolArgs } from '../lib/cli';

const spec = defineCli({
  name: 'bench:live',
  usage: `usage: npm run bench:live -- [--clients 50] [--marks 1000] [--rate 20] [--json]
  the live room: post-to-every-reader latency of marks, against polling every 2 s in the same run`,
  options: {
    clients: { type: 'string', default: '50' },
    marks: { type: 'string', default: '1000' },
    rate: { type: 'string', default: '20' },
    json: { type: 'boolean', default: false },
  },
});
const { values } = parseToolArgs(spec, (parsed) => {
  integerOption('clients', parsed.values.clients, 1);
  integerOption('marks', parsed.values.marks, 1);
  integerOption('rate', parsed.values.rate, 1);
  return parsed;
});
const CLIENTS = Number(values.clients);
const MARKS = Number(values.marks);
const RATE = Number(values.rate);
const log = (...args: unknown[]) => (values.json ? undefined : console.log(...args));
/** Marks in the polling baseline: a quarter of the room's, at least 20. */
const BASELINE_MARKS = Math.max(20, Math.round(MARKS / 4));
/** Enough authors for every mark within the per-user cap. */
const AUTHORS = Math.ceil((MARKS + BASELINE_MARKS) / MAX_MARKS_PER_USER);

/** One reader: its cursor, what it has received (mark label → times received) and when each first arrived. */
interface Reader {
  cookie: string;
  cursor: number;
  received: Map<string, number>;
  firstAt: Map<string, number>;
  inFlight: boolean;
  again: boolean;
  socket?: WebSocket;
  timer?: ReturnType<typeof setInterval>;
}

/** Counts what a reader received (a mark twice is a duplicate) and when each first arrived. */
function receive(reader: Reader, marks: ReadonlyArray<{ label: string }>): void {
  const now = performance.now();
  for (const m of marks) {
    reader.received.set(m.label, (reader.received.get(m.label) ?? 0) + 1);
    if (!reader.firstAt.has(m.label)) reader.firstAt.set(m.label, now);
  }
}

async function catchUp(bench: BenchServer, reader: Reader): Promise<void> {
  // One request at a time per reader; a nudge during one asks again after it (as the page does).
  if (reader.inFlight) {
    reader.again = true;
    return;
  }
  reader.inFlight = true;
  try {
    do {
      reader.again = false;
      const page = await readMarks(bench, reader);
      if (!page) break;
      receive(reader, page.marks);
      reader.cursor = Math.max(reader.cursor, page.cursor);
    } while (reader.again);
  } finally {
    reader.inFlight = false;
  }
}

/** Reads that failed (a dropped connection, a 5xx) and were tried again, as a page tries again; and those given up until the next nudge or poll. */
let readRetries = 0;
let readsGivenUp = 0;

/** `attempt` tried up to five times, 250 ms × n apart, as a page tries again; `onRetry` counts each retry. */
async function retried<T>(attempt: () => Promise<T>, onRetry: () => void): Promise<T> {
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

/** One read of the marks after the reader's cursor (a dropped connection, a timeout or a 5xx tried again); null when the server does not answer. */
async function readMarks(bench: BenchServer, reader: Reader): Promise<MarksPage | null> {
  const read = async () => {
    const response = await fetch(`${bench.origin}/api/datasets/${bench.datasetId}/marks?after=${reader.cursor}`, {
      headers: { Cookie: reader.cookie },
      signal: AbortSignal.timeout(30_000),
    });
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    return (await response.json()) as MarksPage;
  };
  return retried(read, () => readRetries++).catch(() => {
    readsGivenUp++;
    return null;
  });
}

/** How long each POST of the last batch took (until its answer), ms. */
const postMs: number[] = [];
/** Posts sent again after the dev server's proxy dropped them (503), and sockets opened again. */
let retries = 0;
let reconnects = 0;
let finishing = false;
const postFigures = () => {
  const sorted = [...postMs].sort((a, b) => a - b);
  return { p50Ms: percentile(sorted, 50), p99Ms: percentile(sorted, 99) };
};

/** Posts `count` marks at RATE a second, round-robin over the authors; returns each label's POST start time. */
async function post(bench: BenchServer, authors: string[], prefix: string, count: number): Promise<Map<string, number>> {
  const started = new Map<string, number>();
  postMs.length = 0;
  const interval = 1000 / RATE;
  const t0 = performance.now();
  const posts: Array<Promise<void>> = [];
  for (let i = 0; i < count; i++) {
    const wait = t0 + i * interval - performance.now();
    if (wait > 0) await new Promise((r) => setTimeout(r, wait));
    const label = `${prefix}-${i}`;
    started.set(label, performance.now());
    const body = JSON.stringify({ id: crypto.randomUUID(), kind: 'point', points: [[(i % 15) + 0.5, 8, 8]], label, colour: '#ff8800' });
    // The mark's id is the client's own, so sending it again is safe: wrangler dev's proxy answers
    // 503 "restarted mid-request" now and then under load, and the post is then sent again.
    const send = async (attempt: number): Promise<void> => {
      const r = await fetch(`${bench.origin}/api/datasets/${bench.datasetId}/marks`, {
        method: 'POST',
        headers: { Origin: bench.origin, 'Content-Type': 'application/json', Cookie: authors[i % authors.length]! },
        body,
      });
      if (r.status === 503 && attempt < 5) {
        retries++;
        await r.arrayBuffer();
        return send(attempt + 1);
      }
      if (r.status !== 201 && r.status !== 200) throw new Error(`a mark was refused: HTTP ${r.status} ${await r.text()}`);
      postMs.push(performance.now() - started.get(label)!);
    };
    posts.push(send(0));
  }
  await Promise.all(posts);
  return started;
}

/** Waits until every reader has every label, or the deadline passes. */
async function settle(readers: Reader[], labels: string[], deadlineMs: number): Promise<void> {
  const end = performance.now() + deadlineMs;
  while (performance.now() < end && !readers.every((r) => labels.every((l) => r.received.has(l))))
    await new Promise((r) => setTimeout(r, 100));
}

function figures(readers: Reader[], started: Map<string, number>) {
  const labels = [...started.keys()];
  // Per mark: until every reader has it. Per (reader, mark): until that reader has it.
  const toAll: number[] = [];
  const each: number[] = [];
  let lost = 0;
  let duplicated = 0;
  for (const label of labels) {
    let worst = 0;
    let complete = true;
    for (const r of readers) {
      const at = r.firstAt.get(label);
      if (at === undefined) {
        lost++;
        complete = false;
        continue;
      }
      if ((r.received.get(label) ?? 0) > 1) duplicated++;
      const ms = at - started.get(label)!;
      each.push(ms);
      worst = Math.max(worst, ms);
    }
    if (complete) toAll.push(worst);
  }
  toAll.sort((a, b) => a - b);
  each.sort((a, b) => a - b);
  return {
    marks: labels.length,
    toEveryClient: { p50Ms: percentile(toAll, 50), p99Ms: percentile(toAll, 99) },
    perClient: { p50Ms: percentile(each, 50), p99Ms: percentile(each, 99) },
    lost,
    duplicated,
  };
}

async function main(): Promise<void> {
  // The readers spread over accounts: one account holds at most MAX_SOCKETS_PER_USER sockets in a room.
  const readerName = (i: number) => `bench-reader-${Math.floor(i / MAX_SOCKETS_PER_USER)}`;
  const users = [
    ...Array.from({ length: Math.ceil(CLIENTS / MAX_SOCKETS_PER_USER) }, (_, i) => ({
      username: readerName(i * MAX_SOCKETS_PER_USER),
      role: 'viewer' as const,
    })),
    ...Array.from({ length: AUTHORS }, (_, i) => ({ username: `bench-author-${i}`, role: 'clinician' as const })),
  ];
  const bench = await startBenchServer('live', users, log);
  try {
    const authors = await Promise.all(Array.from({ length: AUTHORS }, (_, i) => bench.signIn(`bench-author-${i}`)));
    const readers: Reader[] = [];
    for (let i = 0; i < CLIENTS; i++)
      readers.push({
        cookie: await bench.signIn(readerName(i)),
        cursor: 0,
        received: new Map(),
        firstAt: new Map(),
        inFlight: false,
        again: false,
      });
    for (const r of readers) await catchUp(bench, r);

    // The room: each reader's socket, a nudge → what changed after its cursor.
    log(`[bench] ${CLIENTS} readers in the room; ${AUTHORS} author(s) post ${MARKS} marks at ${RATE}/s`);
    // A reader's socket, opened again (and caught up by the cursor) if it closes, as the page does.
    const open = (r: Reader): Promise<void> =>
      new Promise<void>((resolve, reject) => {
        const ws = new WebSocket(`${bench.origin.replace(/^http/, 'ws')}/api/datasets/${bench.datasetId}/room`, {
          headers: { Cookie: r.cookie, Origin: bench.origin },
        });
        ws.on('open', () => resolve());
        ws.on('error', reject);
        ws.on('close', () => {
          if (finishing) return;
          reconnects++;
          setTimeout(
            () =>
              void open(r)
                .then(() => catchUp(bench, r))
                .catch(() => undefined),
            200,
          );
        });
        ws.on('message', (data) => {
          const m = JSON.parse(String(data)) as RoomMarksMessage | { type: 'other' };
          if (m.type !== 'marks') return;
          // As the page does: a push that follows what the reader has is applied; a gap is asked for.
          const next = pushedChange(r.cursor, m);
          if (next === 'gap') void catchUp(bench, r);
          if (next !== 'apply') return;
          receive(r, m.marks);
          r.cursor = m.cursor;
        });
        r.socket = ws;
      });
    // A socket the dev server drops as it opens (a 503 from its proxy) is opened again, as the page does.
    await Promise.all(
      readers.map((r) =>
        retried(
          () => open(r),
          () => reconnects++,
        ),
      ),
    );
    const live = await post(bench, authors, 'live', MARKS);
    await settle(readers, [...live.keys()], 10_000);
    const room = { ...figures(readers, live), post: postFigures(), retries, reconnects };
    finishing = true;
    for (const r of readers) r.socket?.close();
    retries = 0;

    // The baseline: the same readers polling every MARKS_POLL_MS, as the pages do without the room.
    const baselineMarks = BASELINE_MARKS;
    log(`[bench] baseline: the same readers poll every ${MARKS_POLL_MS} ms; ${baselineMarks} marks`);
    for (const r of readers) r.timer = setInterval(() => void catchUp(bench, r), MARKS_POLL_MS);
    const polled = await post(bench, authors, 'polled', baselineMarks);
    await settle(readers, [...polled.keys()], 10_000);
    for (const r of readers) clearInterval(r.timer);
    const polling = { ...figures(readers, polled), post: postFigures(), retries, reconnects: 0 };

    const result = {
      clients: CLIENTS,
      rate: RATE,
      room,
      polling,
      reads: { retried: readRetries, givenUp: readsGivenUp },
      ok: room.lost === 0 && room.duplicated === 0 && polling.lost === 0 && polling.duplicated === 0,
    };
    if (values.json) console.log(JSON.stringify(result));
    else {
      const row = (name: string, f: typeof room) =>
        `| ${name} | ${f.marks} | ${f.post.p50Ms.toFixed(0)} | ${f.toEveryClient.p50Ms.toFixed(0)} | ${f.toEveryClient.p99Ms.toFixed(0)} | ${f.perClient.p50Ms.toFixed(0)} | ${f.perClient.p99Ms.toFixed(0)} | ${f.lost} | ${f.duplicated} |`;
      console.log('| delivery | marks | POST p50 ms | to every client p50 ms | p99 ms | per client p50 ms | p99 ms | lost | duplicated |');
      console.log('|---|---|---|---|---|---|---|---|---|');
      console.log(row('live room (pushed; a gap is asked for by the cursor)', room));
      console.log(row(`polling every ${MARKS_POLL_MS} ms (baseline)`, polling));
      console.log(
        `posts sent again after a dev-server 503: ${room.retries} (room phase), ${polling.retries} (polling phase); sockets reopened: ${room.reconnects}; reads tried again ${readRetries}, given up until the next nudge or poll ${readsGivenUp}`,
      );
      console.log(
        `room / polling, p50 to every client: ${(room.toEveryClient.p50Ms / polling.toEveryClient.p50Ms).toFixed(3)}; ${result.ok ? 'nothing lost or duplicated' : 'LOST OR DUPLICATED'}`,
      );
    }
    if (!result.ok) process.exitCode = 1;
  } finally {
    await bench.stop();
  }
}

await main();
