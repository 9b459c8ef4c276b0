// npm run bench:chaos -- [--clients 12] [--writes 450] [--kills 2] [--json]
// Against `wrangler dev` on loopback with a fresh local D1: `clients` clients (each its own account
// and session) make `writes` writes between them, marks and feedback in turn, each with its own
// id (a mark) or Idempotency-Key (feedback), retrying as the pages do until the Worker answers.
// Meanwhile the Worker's whole process tree is killed with SIGKILL `kills` times (no shutdown, as a
// crash or a power cut) and started again on the same state. Printed: the writes, the retries, the
// time down, and the writes lost (never stored) and doubled (stored twice): both must be 0.
import { WRITE_BUDGETS } from '../../contracts/api/budgets';
import { MAX_MARKS_PER_USER } from '../../contracts/api/marks';
import { defineCli, integerOption, parseToolArgs, UsageError } from '../lib/cli';
import { SAMPLE_VIEW as VIEW } from '../lib/sample-view';
import { type BenchServer, startBenchServer } from './bench-server';

const spec = defineCli({
  name: 'bench:chaos',
  usage: `usage: npm run bench:chaos -- [--clients 12] [--writes 450] [--kills 2] [--json]
  marks and feedback written while the local Worker is killed (SIGKILL) and restarted; lost and doubled writes counted`,
  options: {
    clients: { type: 'string', default: '12' },
    writes: { type: 'string', default: '450' },
    kills: { type: 'string', default: '2' },
    json: { type: 'boolean', default: false },
  },
});
const { values } = parseToolArgs(spec, (parsed) => {
  const clients = integerOption('clients', parsed.values.clients, 1)!;
  const writes = integerOption('writes', parsed.values.writes, 1)!;
  integerOption('kills', parsed.values.kills, 0);
  // Each client's share within one account's caps and hourly budgets.
  const share = Math.ceil(writes / clients);
  if (share / 2 > Math.min(MAX_MARKS_PER_USER, WRITE_BUDGETS.feedback.limit))
    throw new UsageError(`--writes ${writes} over ${clients} clients is more than an account may write; add --clients`);
  return parsed;
});
const CLIENTS = Number(values.clients);
const WRITES = Number(values.writes);
const KILLS = Number(values.kills);
const log = (...args: unknown[]) => (values.json ? undefined : console.log(...args));

/** One write as a client makes it: the same request, sent again until the Worker answers it. */
interface Write {
  kind: 'mark' | 'feedback';
  /** The mark's id, or the feedback's idempotency key (and the tag in its comments). */
  id: string;
  client: number;
}

const sleep = (ms: number) => new Promise((resolve) => setTimeout(resolve, ms));

/** Sends a write until the Worker answers it (201 or 200: stored, now or before); returns how many tries it took. */
async function send(bench: BenchServer, cookie: string, write: Write): Promise<number> {
  const base = `${bench.origin}/api/datasets/${bench.datasetId}`;
  const request = () =>
    write.kind === 'mark'
      ? fetch(`${base}/marks`, {
          method: 'POST',
          headers: { Origin: bench.origin, 'Content-Type': 'application/json', Cookie: cookie },
          body: JSON.stringify({
            id: write.id,
            kind: 'point',
            points: [[2, 2, 1]],
            label: `chaos ${write.id.slice(0, 8)}`,
            colour: '#ff8800',
          }),
          signal: AbortSignal.timeout(20_000),
        })
      : fetch(`${base}/feedback`, {
          method: 'POST',
          headers: { Origin: bench.origin, 'Content-Type': 'application/json', Cookie: cookie, 'Idempotency-Key': write.id },
          body: JSON.stringify({
            name: `Chaos client ${write.client}`,
            email: 'chaos@example.org',
            phone: '+41 21 555 00 00',
            quality: 50,
            feature: 50,
            comments: `chaos ${write.id}`,
            view: VIEW,
          }),
          signal: AbortSignal.timeout(20_000),
        });
  for (let attempt = 1; ; attempt++) {
    try {
      const response = await request();
      await response.arrayBuffer();
      if (response.status === 200 || response.status === 201) return attempt;
      if (response.status < 500 && response.status !== 429) throw new Error(`a ${write.kind} was refused: HTTP ${response.status}`);
    } catch (err) {
      if ((err as Error).message.startsWith('a ')) throw err;
      // The Worker is down or the answer was lost: try again, as the pages do.
    }
    if (attempt > 400) throw new Error(`a ${write.kind} was never answered after ${attempt} tries`);
    await sleep(Math.min(2000, 100 * attempt));
  }
}

/** Every stored mark id and feedback tag, read back through the API once the Worker is up. */
async function stored(bench: BenchServer, cookie: string): Promise<{ marks: string[]; feedback: string[] }> {
  const base = `${bench.origin}/api/datasets/${bench.datasetId}`;
  const marks = (await (await fetch(`${base}/marks`, { headers: { Cookie: cookie } })).json()) as { marks: Array<{ id: string }> };
  const feedback: string[] = [];
  let cursor = 0;
  for (;;) {
    const page = (await (await fetch(`${base}/feedback?after=${cursor}&limit=500`, { headers: { Cookie: cookie } })).json()) as {
      entries: Array<{ comments: string }>;
      cursor: number;
      more: boolean;
    };
    feedback.push(...page.entries.map((e) => e.comments.replace(/^chaos /, '')));
    cursor = page.cursor;
    if (!page.more) break;
  }
  return { marks: marks.marks.map((m) => m.id), feedback };
}

/** Lost: a write answered but not stored. Doubled: stored more than once. */
function tally(writes: Write[], found: { marks: string[]; feedback: string[] }) {
  const counts = new Map<string, number>();
  for (const id of [...found.marks, ...found.feedback]) counts.set(id, (counts.get(id) ?? 0) + 1);
  return {
    lost: writes.filter((w) => !counts.has(w.id)).length,
    doubled: writes.filter((w) => (counts.get(w.id) ?? 0) > 1).length,
  };
}

async function main(): Promise<void> {
  const accounts = Array.from({ length: CLIENTS }, (_, i) => ({ username: `chaos-${i}`, role: 'clinician' as const }));
  const bench = await startBenchServer('chaos', accounts, log);
  try {
    const cookies = await Promise.all(accounts.map((a) => bench.signIn(a.username)));
    const writes: Write[] = Array.from({ length: WRITES }, (_, i) => ({
      kind: i % 2 === 0 ? 'mark' : 'feedback',
      id: crypto.randomUUID(),
      client: i % CLIENTS,
    }));
    log(`[bench] ${CLIENTS} clients make ${WRITES} writes (marks and feedback) while the Worker is killed ${KILLS} times`);
    let done = 0;
    let tries = 0;
    const started = performance.now();
    const clients = Array.from({ length: CLIENTS }, async (_, client) => {
      for (const write of writes.filter((w) => w.client === client)) {
        const attempts = await send(bench, cookies[client]!, write);
        tries += attempts;
        done++;
      }
    });
    // The kills, spread over the run: each when its share of the writes is done.
    let downMs = 0;
    for (let k = 1; k <= KILLS; k++) {
      while (done < (WRITES * k) / (KILLS + 1)) await sleep(20);
      const down = performance.now();
      await bench.crashAndRestart();
      downMs += performance.now() - down;
      log(`[bench] killed and restarted the Worker (${k}/${KILLS}) after ${done} writes`);
    }
    await Promise.all(clients);
    const seconds = (performance.now() - started) / 1000;
    const { lost, doubled } = tally(writes, await stored(bench, cookies[0]!));
    const result = {
      clients: CLIENTS,
      writes: WRITES,
      kills: KILLS,
      retries: tries - WRITES,
      downSeconds: downMs / 1000,
      seconds,
      lost,
      doubled,
    };
    if (values.json) console.log(JSON.stringify(result));
    else {
      log(`[bench] ${WRITES} writes in ${seconds.toFixed(1)} s, ${result.retries} retries, ${(downMs / 1000).toFixed(1)} s down`);
      log(`[bench] lost ${lost}, doubled ${doubled}`);
    }
    if (lost || doubled) process.exitCode = 1;
  } finally {
    await bench.stop();
  }
}

main().catch((err: unknown) => {
  console.error(`bench:chaos: ${(err as Error).message}`);
  process.exit(1);
});
