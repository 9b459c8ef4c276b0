// npm run bench:live -- [--clients 50] [--marks 1000] [--rate 20] [--threads 4] [--beside N] [--json]
// Against `wrangler dev` on loopback with a fresh local D1: `clients` readers join one dataset's
// reading room (each its own session and WebSocket) while authors post `marks` at a steady `rate`
// a second. The room pushes each change; a reader applies it when it follows what the reader has,
// and asks the API by its cursor when one is missing (as the viewer does).
// Printed: per mark, the time from the start of its POST until every reader has it (p50, p99),
// the same per reader, and the (reader, mark) pairs lost (never received) and duplicated (pushed
// again once held; a read's page is merged by id, as the page's mark store merges it): both must be 0. The baseline, in the same run: the same readers polling every 2 s as the
// pages do without the room, for a quarter of the marks. The readers live in worker threads of
// their own (live-readers.ts), so the timing is not the posting thread's event loop; `--beside N`
// runs N CPU-bound processes beside the server for the whole run (contention), and stops them
// however the run ends.
import { spawn, type ChildProcess } from 'node:child_process';
import { Worker } from 'node:worker_threads';
import { MAX_MARKS_PER_USER } from '../../contracts/api/marks';
import { MAX_SOCKETS_PER_USER } from '../../contracts/api/room';
import { MARKS_POLL_MS } from '../../site/src/viewer/marks-sync';
import { percentile, startBenchServer, type BenchServer } from './bench-server';
import type { ReadersCommand, ReadersCounters, ReadersReport, ReadersSetup } from './live-readers';
import { defineCli, integerOption, parseToolArgs } from '../lib/cli';

const spec = defineCli({
  name: 'bench:live',
  usage: `usage: npm run bench:live -- [--clients 50] [--marks 1000] [--rate 20] [--threads 4] [--beside N] [--json]
  the live room: post-to-every-reader latency of marks, against polling every 2 s in the same run
  --threads T   worker threads the readers are spread over (their sockets and timing off the posting thread)
  --beside N    N CPU-bound processes run beside the server for the whole run (latency under contention)
  --drop S      every S seconds of the room phase, one reader's socket is cut (it reopens and catches up by its cursor)`,
  options: {
    threads: { type: 'string', default: '4' },
    beside: { type: 'string', default: '0' },
    drop: { type: 'string', default: '0' },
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
  integerOption('threads', parsed.values.threads, 1);
  integerOption('beside', parsed.values.beside, 0);
  integerOption('drop', parsed.values.drop, 0);
  return parsed;
});
const CLIENTS = Number(values.clients);
const MARKS = Number(values.marks);
const RATE = Number(values.rate);
const THREADS = Math.min(Number(values.threads), CLIENTS);
const BESIDE = Number(values.beside);
const DROP_S = Number(values.drop);
const log = (...args: unknown[]) => (values.json ? undefined : console.log(...args));
/** Marks in the polling baseline: a quarter of the room's, at least 20. */
const BASELINE_MARKS = Math.max(20, Math.round(MARKS / 4));
/** Enough authors for every mark within the per-user cap. */
const AUTHORS = Math.ceil((MARKS + BASELINE_MARKS) / MAX_MARKS_PER_USER);

/** How long each POST of the last batch took (until its answer), ms. */
const postMs: number[] = [];
/** Posts sent again after the dev server's proxy dropped them (503) or the connection failed. */
let retries = 0;
/** Why posts were sent again: the 503's first words, or the connection's error. */
const retryReasons = new Map<string, number>();
const noteRetry = (why: string) => retryReasons.set(why, (retryReasons.get(why) ?? 0) + 1);
/** The marks whose post was sent more than once (their latency holds the retry's wait). */
const retried = new Set<string>();
/** Absolute milliseconds, as the reader threads stamp what arrives. */
const now = () => performance.timeOrigin + performance.now();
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
  let failure: unknown;
  for (let i = 0; i < count; i++) {
    if (failure) break;
    const wait = t0 + i * interval - performance.now();
    if (wait > 0) await new Promise((r) => setTimeout(r, wait));
    const label = `${prefix}-${i}`;
    started.set(label, now());
    const body = JSON.stringify({ id: crypto.randomUUID(), kind: 'point', points: [[(i % 15) + 0.5, 8, 8]], label, colour: '#ff8800' });
    // The mark's id is the client's own, so sending it again is safe: wrangler dev's proxy answers
    // 503 "restarted mid-request" now and then under load, and a connection may drop; the post is
    // then sent again, as the page does (a few times, 250 ms × n apart).
    const send = async (attempt: number): Promise<void> => {
      const again = async () => {
        retries++;
        retried.add(label);
        await new Promise((r) => setTimeout(r, 250 * (attempt + 1)));
        return send(attempt + 1);
      };
      let r: Response;
      try {
        r = await fetch(`${bench.origin}/api/datasets/${bench.datasetId}/marks`, {
          method: 'POST',
          headers: { Origin: bench.origin, 'Content-Type': 'application/json', Cookie: authors[i % authors.length]! },
          body,
          signal: AbortSignal.timeout(60_000),
        });
      } catch (err) {
        noteRetry(`connection: ${String((err as Error).cause ?? (err as Error).message).slice(0, 60)}`);
        if (attempt < 5) return again();
        throw err;
      }
      if (r.status === 503 && attempt < 5) {
        noteRetry(`503: ${(await r.text()).slice(0, 40)}`);
        return again();
      }
      if (r.status !== 201 && r.status !== 200) throw new Error(`a mark was refused: HTTP ${r.status} ${await r.text()}`);
      postMs.push(now() - started.get(label)!);
    };
    // Handled at once, so a post that fails (the run interrupted, the server gone) is reported below, not as an unhandled rejection.
    posts.push(send(0).catch((err: unknown) => void (failure ??= err)));
  }
  await Promise.all(posts);
  if (failure) throw failure;
  return started;
}

/** The reader threads: each holds its share of the readers and answers commands by id. */
interface ReaderThreads {
  run(command: ReadersCommand['do']): Promise<unknown[]>;
  stop(): Promise<void>;
}

/** A thread's entry: tsx's loader registered in the thread (a worker does not inherit it), then the readers' module. */
const READERS_ENTRY = `import('tsx/esm/api').then(({ register }) => { register(); return import(${JSON.stringify(new URL('./live-readers.ts', import.meta.url).href)}); })`;

async function startReaderThreads(bench: BenchServer, cookies: string[]): Promise<ReaderThreads> {
  const share = Math.ceil(cookies.length / THREADS);
  const threads = await Promise.all(
    Array.from({ length: THREADS }, async (_, t) => {
      const setup: ReadersSetup = { origin: bench.origin, datasetId: bench.datasetId, cookies: cookies.slice(t * share, (t + 1) * share) };
      const thread = new Worker(READERS_ENTRY, { eval: true, workerData: setup });
      await new Promise<void>((resolve, reject) => {
        thread.once('message', () => resolve());
        thread.once('error', reject);
      });
      return thread;
    }),
  );
  let next = 0;
  const ask = (thread: Worker, command: ReadersCommand['do']) =>
    new Promise<unknown>((resolve, reject) => {
      const id = next++;
      const onMessage = (m: { id: number; out?: unknown; error?: string }) => {
        if (m.id !== id) return;
        thread.off('message', onMessage);
        thread.off('error', reject);
        if (m.error !== undefined) reject(new Error(`a reader thread failed: ${m.error}`));
        else resolve(m.out);
      };
      thread.on('message', onMessage);
      thread.once('error', reject);
      thread.postMessage({ id, do: command } satisfies ReadersCommand);
    });
  return {
    run: (command) => Promise.all(threads.map((t) => ask(t, command))),
    // Ending a thread closes its sockets; nothing waits on a thread that stopped answering.
    stop: async () => void (await Promise.all(threads.map((t) => t.terminate()))),
  };
}

/** Waits until every reader has `expected` labels, or the deadline passes. */
async function settle(threads: ReaderThreads, expected: number, deadlineMs: number): Promise<void> {
  const end = performance.now() + deadlineMs;
  while (performance.now() < end) {
    const counts = (await threads.run('count')) as number[][];
    if (counts.every((thread) => thread.every((n) => n >= expected))) return;
    await new Promise((r) => setTimeout(r, 100));
  }
}

/** What every reader received, from the threads, and their counters summed. */
async function collect(threads: ReaderThreads): Promise<{ readers: Array<Map<string, [number, number]>>; counters: ReadersCounters }> {
  const reports = (await threads.run('report')) as Array<{ readers: ReadersReport; counters: ReadersCounters }>;
  const counters: ReadersCounters = { readRetries: 0, readsGivenUp: 0, reconnects: 0 };
  for (const r of reports) for (const k of Object.keys(counters) as Array<keyof ReadersCounters>) counters[k] += r.counters[k];
  return {
    readers: reports.flatMap((r) => r.readers.map((entries) => new Map(entries.map(([l, at, n]) => [l, [at, n] as [number, number]])))),
    counters,
  };
}

function figures(readers: Array<Map<string, [number, number]>>, started: Map<string, number>) {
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
      const got = r.get(label);
      if (got === undefined) {
        lost++;
        complete = false;
        continue;
      }
      if (got[1] > 1) duplicated++;
      const ms = got[0] - started.get(label)!;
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

/** N CPU-bound processes (an endless loop each), for latency under contention; stopped by the caller however it ends. */
function startCpuHogs(n: number): ChildProcess[] {
  return Array.from({ length: n }, () => spawn(process.execPath, ['-e', 'for (;;) {}'], { stdio: 'ignore' }));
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
  let bench: BenchServer | null = null;
  let threads: ReaderThreads | null = null;
  let hogs: ChildProcess[] = [];
  // However the run ends (done, failed, or interrupted), what it started stops.
  const stopAll = async () => {
    for (const h of hogs) h.kill('SIGKILL');
    hogs = [];
    await threads?.stop();
    threads = null;
    await bench?.stop();
    bench = null;
  };
  const onSignal = () => void stopAll().finally(() => process.exit(130));
  for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP'] as const) process.once(signal, onSignal);
  try {
    bench = await startBenchServer('live', users, log);
    const server = bench;
    const authors = await Promise.all(Array.from({ length: AUTHORS }, (_, i) => server.signIn(`bench-author-${i}`)));
    const cookies: string[] = [];
    for (let i = 0; i < CLIENTS; i++) cookies.push(await server.signIn(readerName(i)));
    hogs = startCpuHogs(BESIDE);
    log(
      `[bench] ${CLIENTS} readers in the room over ${THREADS} thread(s); ${AUTHORS} author(s) post ${MARKS} marks at ${RATE}/s${BESIDE ? `; ${BESIDE} CPU-bound process(es) beside` : ''}`,
    );
    const readerThreads = await startReaderThreads(server, cookies);
    threads = readerThreads;
    await readerThreads.run('open');
    const dropping = DROP_S ? setInterval(() => void readerThreads.run('drop').catch(() => undefined), DROP_S * 1000) : undefined;
    const live = await post(server, authors, 'live', MARKS).finally(() => clearInterval(dropping));
    await settle(readerThreads, MARKS, 10_000);
    const roomPost = { post: postFigures(), retries };
    retries = 0;

    // The baseline: the same readers polling every MARKS_POLL_MS, as the pages do without the room.
    const baselineMarks = BASELINE_MARKS;
    log(`[bench] baseline: the same readers poll every ${MARKS_POLL_MS} ms; ${baselineMarks} marks`);
    await readerThreads.run('poll');
    const polled = await post(server, authors, 'polled', baselineMarks);
    await settle(readerThreads, MARKS + baselineMarks, 10_000);
    await readerThreads.run('quiet');
    const { readers, counters } = await collect(readerThreads);
    const room = { ...figures(readers, live), ...roomPost, reconnects: counters.reconnects };
    // The same figures over the marks posted once: what the Worker and the room give, without the
    // dev server's proxy failures that a client has to send again.
    const once = figures(readers, new Map([...live].filter(([label]) => !retried.has(label))));
    const polling = { ...figures(readers, polled), post: postFigures(), retries, reconnects: 0 };

    const result = {
      clients: CLIENTS,
      rate: RATE,
      threads: THREADS,
      beside: BESIDE,
      dropEverySeconds: DROP_S,
      room,
      roomPostedOnce: once,
      polling,
      reads: { retried: counters.readRetries, givenUp: counters.readsGivenUp },
      ok: room.lost === 0 && room.duplicated === 0 && polling.lost === 0 && polling.duplicated === 0,
    };
    if (values.json) console.log(JSON.stringify(result));
    else {
      const row = (name: string, f: typeof room) =>
        `| ${name} | ${f.marks} | ${f.post.p50Ms.toFixed(0)} | ${f.post.p99Ms.toFixed(0)} | ${f.toEveryClient.p50Ms.toFixed(0)} | ${f.toEveryClient.p99Ms.toFixed(0)} | ${f.perClient.p50Ms.toFixed(0)} | ${f.perClient.p99Ms.toFixed(0)} | ${f.lost} | ${f.duplicated} |`;
      console.log(
        '| delivery | marks | POST p50 ms | POST p99 ms | to every client p50 ms | p99 ms | per client p50 ms | p99 ms | lost | duplicated |',
      );
      console.log('|---|---|---|---|---|---|---|---|---|---|');
      console.log(row('live room (pushed; a gap is asked for by the cursor)', room));
      console.log(row(`polling every ${MARKS_POLL_MS} ms (baseline)`, polling));
      console.log(
        `posts sent again after a dev-server 503 or a dropped connection: ${room.retries} (room phase), ${polling.retries} (polling phase)${retryReasons.size ? ` (${[...retryReasons].map(([why, n]) => `${n} × ${why}`).join('; ')})` : ''}; sockets reopened: ${room.reconnects}; reads tried again ${counters.readRetries}, given up until the next nudge or poll ${counters.readsGivenUp}`,
      );
      console.log(
        `the ${once.marks} marks posted once (not sent again): to every client p50 ${once.toEveryClient.p50Ms.toFixed(0)} ms, p99 ${once.toEveryClient.p99Ms.toFixed(0)} ms`,
      );
      console.log(
        `room / polling, p50 to every client: ${(room.toEveryClient.p50Ms / polling.toEveryClient.p50Ms).toFixed(3)}; ${result.ok ? 'nothing lost or duplicated' : 'LOST OR DUPLICATED'}`,
      );
    }
    if (!result.ok) process.exitCode = 1;
  } finally {
    await stopAll();
    for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP'] as const) process.off(signal, onSignal);
  }
}

await main();
