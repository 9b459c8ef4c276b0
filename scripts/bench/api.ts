// npm run bench:api -- [--clients N] [--entries N] [--duplicates FRACTION] [--json]
// Against `wrangler dev` on loopback with a fresh local D1 and R2: N concurrent clients submit
// feedback with idempotency keys, some sent twice; then the rows are counted. In the same run the
// same load on /api/health is the local ceiling, and the ratio is printed.
import { WRITE_BUDGETS } from '../../contracts/api/budgets';
import { SAMPLE_VIEW as VIEW } from '../lib/sample-view';
import { percentile, startBenchServer } from './bench-server';
import { defineCli, integerOption, parseToolArgs, UsageError } from '../lib/cli';

const spec = defineCli({
  name: 'bench:api',
  usage: `usage: npm run bench:api -- [--clients N] [--entries N] [--duplicates FRACTION] [--json]
  feedback submitted by N concurrent clients (a share sent twice) to a wrangler dev of its own, against /api/health`,
  options: {
    clients: { type: 'string', default: '50' },
    entries: { type: 'string', default: '2000' },
    duplicates: { type: 'string', default: '0.05' },
    json: { type: 'boolean', default: false },
  },
});
const { values } = parseToolArgs(spec, (parsed) => {
  integerOption('clients', parsed.values.clients, 1);
  integerOption('entries', parsed.values.entries, 1);
  const share = Number(parsed.values.duplicates);
  if (!(share >= 0 && share <= 1)) throw new UsageError('--duplicates must be a fraction from 0 to 1');
  return parsed;
});
const CLIENTS = Number(values.clients);
const ENTRIES = Number(values.entries);
const DUPLICATES = Math.round(ENTRIES * Number(values.duplicates));
const log = (...args: unknown[]) => (values.json ? undefined : console.log(...args));
/** Enough accounts for every request within one account's hourly feedback budget (a duplicate is sent by the same account). */
const ACCOUNTS = Math.ceil((ENTRIES + DUPLICATES) / WRITE_BUDGETS.feedback.limit);
const SESSIONS = Math.max(CLIENTS, ACCOUNTS);

interface Sample {
  ms: number;
  status: number;
}

/** Runs jobs with `clients` workers, each a loop over a shared queue. */
async function load(clients: number, jobs: Array<() => Promise<Sample>>): Promise<{ samples: Sample[]; seconds: number }> {
  const samples: Sample[] = [];
  let next = 0;
  const started = performance.now();
  await Promise.all(
    Array.from({ length: clients }, async () => {
      while (next < jobs.length) samples.push(await jobs[next++]!());
    }),
  );
  return { samples, seconds: (performance.now() - started) / 1000 };
}

function figures(run: { samples: Sample[]; seconds: number }) {
  const ms = run.samples.map((s) => s.ms).sort((a, b) => a - b);
  return {
    requests: run.samples.length,
    perSecond: run.samples.length / run.seconds,
    p50Ms: percentile(ms, 50),
    p99Ms: percentile(ms, 99),
    status5xx: run.samples.filter((s) => s.status >= 500 || s.status === 0).length,
    statuses: Object.fromEntries(
      [...new Set(run.samples.map((s) => s.status))].sort().map((code) => [code, run.samples.filter((s) => s.status === code).length]),
    ),
  };
}

/** Deterministic shuffle (so runs are comparable), seeded. */
function shuffle<T>(items: T[], seed = 7): T[] {
  let s = seed;
  const random = () => (s = (s * 1103515245 + 12345) & 0x7fffffff) / 0x7fffffff;
  for (let i = items.length - 1; i > 0; i--) {
    const j = Math.floor(random() * (i + 1));
    [items[i], items[j]] = [items[j]!, items[i]!];
  }
  return items;
}

async function main(): Promise<void> {
  const accounts = Array.from({ length: ACCOUNTS }, (_, i) => ({ username: `bench-clinician-${i}`, role: 'clinician' as const }));
  const bench = await startBenchServer('api', accounts, log);
  const { origin, datasetId } = bench;
  try {
    // Each client has its own session, as 50 open viewers would; client k is account k % ACCOUNTS.
    const cookies: string[] = [];
    for (let i = 0; i < SESSIONS; i++) cookies.push(await bench.signIn(accounts[i % ACCOUNTS]!.username));
    /** A session of entry i's account (entry i belongs to account i % ACCOUNTS), the n-th request's. */
    const sessionFor = (i: number, n: number) => cookies[(i % ACCOUNTS) + ACCOUNTS * (n % Math.floor(SESSIONS / ACCOUNTS))]!;
    const timed = async (request: () => Promise<Response>): Promise<Sample> => {
      const started = performance.now();
      try {
        const response = await request();
        await response.arrayBuffer();
        return { ms: performance.now() - started, status: response.status };
      } catch {
        return { ms: performance.now() - started, status: 0 };
      }
    };
    const submit = (i: number, client: number) => () =>
      timed(() =>
        fetch(`${origin}/api/datasets/${datasetId}/feedback`, {
          method: 'POST',
          headers: {
            Origin: origin,
            'Content-Type': 'application/json',
            Cookie: sessionFor(i, client),
            'Idempotency-Key': `bench-entry-${i.toString().padStart(6, '0')}`,
          },
          body: JSON.stringify({
            name: `Reviewer ${i % 37}`,
            email: 'bench@example.org',
            phone: '+41 21 555 00 00',
            quality: 1 + (i % 100),
            feature: 100 - (i % 100),
            comments: `bench entry ${i}`,
            view: VIEW,
          }),
        }),
      );
    // Every entry once, plus a share sent a second time (by another client, at another moment).
    const indices = shuffle([
      ...Array.from({ length: ENTRIES }, (_, i) => i),
      ...shuffle(
        Array.from({ length: ENTRIES }, (_, i) => i),
        11,
      ).slice(0, DUPLICATES),
    ]);
    log(`[bench] ${CLIENTS} clients submit ${ENTRIES} entries, ${DUPLICATES} of them twice (${indices.length} requests)`);
    // Warm-up: the first requests compile the Worker and open the database.
    await load(
      4,
      Array.from({ length: 20 }, () => () => timed(() => fetch(`${origin}/api/health`))),
    );
    const feedback = figures(
      await load(
        CLIENTS,
        indices.map((i, n) => submit(i, n)),
      ),
    );

    const health = figures(
      await load(
        CLIENTS,
        indices.map(() => () => timed(() => fetch(`${origin}/api/health`))),
      ),
    );

    // Count what was stored, through the API.
    const seen = new Map<string, number>();
    let cursor = 0;
    let total = 0;
    for (;;) {
      const response = await fetch(`${origin}/api/datasets/${datasetId}/feedback?after=${cursor}&limit=500`, {
        headers: { Cookie: cookies[0]! },
      });
      const page = (await response.json()) as { entries: Array<{ comments: string }>; cursor: number; total: number; more: boolean };
      for (const e of page.entries) seen.set(e.comments, (seen.get(e.comments) ?? 0) + 1);
      cursor = page.cursor;
      total = page.total;
      if (!page.more) break;
    }
    const rows = [...seen.values()].reduce((a, b) => a + b, 0);
    const duplicates = [...seen.values()].filter((n) => n > 1).length;
    const result = {
      clients: CLIENTS,
      entries: ENTRIES,
      sentTwice: DUPLICATES,
      feedback,
      health,
      rows,
      totalReported: total,
      distinctEntries: seen.size,
      duplicates,
      ratio: { throughput: feedback.perSecond / health.perSecond, p50: feedback.p50Ms / health.p50Ms, p99: feedback.p99Ms / health.p99Ms },
      ok: rows === ENTRIES && seen.size === ENTRIES && duplicates === 0 && feedback.status5xx === 0 && health.status5xx === 0,
    };
    if (values.json) {
      console.log(JSON.stringify(result));
    } else {
      const row = (name: string, f: ReturnType<typeof figures>) =>
        `| ${name} | ${f.requests} | ${f.perSecond.toFixed(0)} | ${f.p50Ms.toFixed(1)} | ${f.p99Ms.toFixed(1)} | ${f.status5xx} | ${JSON.stringify(f.statuses)} |`;
      console.log('| load | requests | req/s | p50 ms | p99 ms | 5xx | statuses |');
      console.log('|---|---|---|---|---|---|---|');
      console.log(row('POST feedback', feedback));
      console.log(row('GET /api/health (ceiling)', health));
      console.log(
        `feedback / health: throughput ${result.ratio.throughput.toFixed(2)}, p50 ${result.ratio.p50.toFixed(2)}, p99 ${result.ratio.p99.toFixed(2)}`,
      );
      console.log(
        `rows ${rows} (expected ${ENTRIES}), distinct ${seen.size}, duplicates ${duplicates}, total reported ${total}: ${result.ok ? 'OK' : 'MISMATCH'}`,
      );
    }
    if (!result.ok) process.exitCode = 1;
  } finally {
    await bench.stop();
  }
}

await main();
