// npm run bench:sheet -- [--entries 10000] [--runs 3] [--json]
// The feedback sheet of a study with many entries, in Debian's Chromium against `wrangler dev` on
// loopback: the time from navigation until the first rows are on the page, with the sheet as it is
// (the newest page of 100 rows shown first, the page's `sheet-first-rows` mark) and, in the same run
// as the baseline, with every row in one table once all are read (`?rows=all`, `sheet-ready`: what
// the sheet did before it paged).
// Target: under a second at 10,000 entries.
import { chromium } from 'playwright-core';
import { CHROMIUM, CHROMIUM_ARGS, ensureChromium } from '../lib/chromium';
import type { Statement } from '../lib/store';
import { startBenchServer } from './bench-server';
import { SAMPLE_VIEW as VIEW } from '../lib/sample-view';
import { defineCli, integerOption, parseToolArgs } from '../lib/cli';

const spec = defineCli({
  name: 'bench:sheet',
  usage: `usage: npm run bench:sheet -- [--entries 10000] [--runs 3] [--json]
  the feedback sheet's first rows against every row in one table, in Chromium`,
  options: {
    entries: { type: 'string', default: '10000' },
    runs: { type: 'string', default: '3' },
    json: { type: 'boolean', default: false },
  },
});
const { values } = parseToolArgs(spec, (parsed) => {
  integerOption('entries', parsed.values.entries, 1);
  integerOption('runs', parsed.values.runs, 1);
  return parsed;
});
const ENTRIES = Number(values.entries);
const RUNS = Number(values.runs);
const log = (...args: unknown[]) => (values.json ? undefined : console.log(...args));

async function main(): Promise<void> {
  await ensureChromium();
  const bench = await startBenchServer('sheet', [{ username: 'bench-clinician', role: 'clinician' }], log, async (store, datasetId) => {
    const [user] = await store.query<{ id: string }>("SELECT id FROM users WHERE username = 'bench-clinician'");
    const now = Date.now() - ENTRIES * 1000;
    const statements: Statement[] = [];
    // D1 binds at most 100 parameters a statement: 8 rows of 12.
    for (let start = 0; start < ENTRIES; start += 8) {
      const rows = Array.from({ length: Math.min(8, ENTRIES - start) }, (_, k) => start + k);
      statements.push([
        `INSERT INTO feedback (id, dataset_id, user_id, idempotency_key, name, email, phone, quality, feature, comments, view_state, created_at) VALUES ${rows.map(() => '(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)').join(', ')}`,
        rows.flatMap((i) => [
          crypto.randomUUID(),
          datasetId,
          user!.id,
          `bench-${i}`.padEnd(12, '-'),
          `Reviewer ${i % 97}`,
          'bench@example.org',
          '+41 21 555 00 00',
          1 + (i % 100),
          100 - (i % 100),
          `Entry ${i}: a comment of some length, as reviewers write them.`,
          VIEW,
          now + i * 1000,
        ]),
      ]);
    }
    for (let i = 0; i < statements.length; i += 100) await store.batch(statements.slice(i, i + 100));
    log(`[bench] ${ENTRIES} feedback entries stored`);
  });
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
    page.on('pageerror', (err) => log(`[bench] page error: ${err.message}`));
    await page.goto(`${bench.origin}/`);
    await page.getByLabel('Username').fill('bench-clinician');
    await page.getByLabel('Password', { exact: true }).fill(bench.password);
    await page.getByRole('button', { name: 'Sign in' }).click();
    await page.getByRole('heading', { name: 'Your datasets' }).waitFor();
    const firstRows = async (query: string) => {
      await page.goto(`${bench.origin}/feedback/?id=${bench.datasetId}${query}`);
      await page.locator('body[data-sheet-ready]').waitFor({ state: 'attached', timeout: 300_000 });
      if ((await page.locator('body').getAttribute('data-sheet-ready')) !== 'true')
        throw new Error(`the sheet failed: ${await page.locator('#sheet-status').textContent()}`);
      // Paged, the first page shows before the rest is read ('sheet-first-rows'); with every row, only
      // once all are read and drawn ('sheet-ready').
      const mark = query.includes('rows=all') ? 'sheet-ready' : 'sheet-first-rows';
      return page.evaluate(
        (name) => ({
          ms: performance.getEntriesByName(name)[0]!.startTime,
          rows: document.querySelectorAll('#sheet tbody tr').length,
          entries: Number(document.body.dataset['entries']),
        }),
        mark,
      );
    };
    // Interleaved, after a warm-up, so a busy spell slows both alike.
    await firstRows('');
    const paged: number[] = [];
    const all: number[] = [];
    let rows = { paged: 0, all: 0, entries: 0 };
    for (let r = 0; r < RUNS; r++) {
      const a = await firstRows('');
      const b = await firstRows('&rows=all');
      paged.push(a.ms);
      all.push(b.ms);
      rows = { paged: a.rows, all: b.rows, entries: a.entries };
    }
    const median = (xs: number[]) => [...xs].sort((x, y) => x - y)[Math.floor(xs.length / 2)]!;
    const result = {
      entries: ENTRIES,
      loaded: rows.entries,
      pagedMs: median(paged),
      allRowsMs: median(all),
      rows,
      ratio: median(paged) / median(all),
      ok: rows.entries === ENTRIES && median(paged) < 1000,
    };
    if (values.json) console.log(JSON.stringify(result));
    else {
      console.log('| sheet | rows on the page | first rows, median ms |');
      console.log('|---|---|---|');
      console.log(`| paged (100 a page) | ${rows.paged} | ${result.pagedMs.toFixed(0)} |`);
      console.log(`| every row in one table (baseline) | ${rows.all} | ${result.allRowsMs.toFixed(0)} |`);
      console.log(
        `${rows.entries} of ${ENTRIES} entries loaded; paged / all rows: ${result.ratio.toFixed(2)}; target under 1000 ms: ${result.pagedMs < 1000 ? 'met' : 'NOT MET'}`,
      );
    }
    if (!result.ok) process.exitCode = 1;
  } finally {
    await browser.close();
    await bench.stop();
  }
}

await main();
