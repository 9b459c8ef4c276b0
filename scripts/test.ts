// `npm test`: every check of the project, in order, then one closing line summed over all runners.
// Runners: typecheck (site, worker, worker tests, scripts and Node tests, and the formatter's check), Vitest unit (Node),
// Vitest worker (workerd with real D1 and R2), Playwright end-to-end (Debian's Chromium against a
// wrangler dev this run starts on a free port and stops; one smoke test drives Debian's Firefox ESR).
import { existsSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import { ensureChromium } from './lib/chromium';
import { ensureFirefox } from './lib/firefox';
import { buildSite, generateWorkerTypes } from './lib/local-setup';
import { bin, fromRoot } from './lib/paths';
import { run } from './lib/run';
import { closingLine, failureDigest, fromPlaywrightJson, fromVitestJson, total, type Tally } from './lib/tally';

const OUT = fromRoot('.test-output');
const tallies: Tally[] = [];
/** Why end-to-end tests failed, by reason, printed again just above the closing line. */
const digest: string[] = [];

function readJson(path: string): unknown {
  return existsSync(path) ? JSON.parse(readFileSync(path, 'utf8')) : {};
}

function banner(title: string): void {
  console.log(`\n=== ${title} ===`);
}

/** A step that must work for anything else to mean something (browser, build). */
async function prerequisite(name: string, step: () => Promise<void>): Promise<boolean> {
  try {
    await step();
    return true;
  } catch (err) {
    console.error(`[tessera] ${name} failed: ${(err as Error).message}`);
    tallies.push({ name, passed: 0, failed: 1, skipped: 0 });
    return false;
  }
}

async function typecheck(): Promise<void> {
  banner('typecheck');
  const checks: Array<[string, string, string[]]> = [
    ['site (astro check)', bin('astro'), ['check', '--root', 'site']],
    ['worker', bin('tsc'), ['-p', 'worker']],
    ['worker tests', bin('tsc'), ['-p', 'tests/worker']],
    ['scripts and node tests', bin('tsc'), ['-p', '.']],
    ['formatting (biome format)', bin('biome'), ['format', '.']],
  ];
  const tally: Tally = { name: 'typecheck', passed: 0, failed: 0, skipped: 0 };
  for (const [name, command, args] of checks) {
    const result = await run(command, args, { capture: true });
    if (result.code === 0) {
      tally.passed++;
      console.log(`  ✓ ${name}`);
    } else {
      tally.failed++;
      console.log(`  ✗ ${name}\n${result.output}`);
    }
  }
  tallies.push(tally);
}

async function vitest(name: string, config: string): Promise<void> {
  banner(name);
  const report = `${OUT}/${name}.json`;
  await run(bin('vitest'), ['run', '--config', config, '--reporter=default', '--reporter=json', `--outputFile.json=${report}`]);
  const tally = fromVitestJson(name, readJson(report));
  if (tally.passed + tally.failed === 0) tally.failed = 1; // a runner that ran nothing has failed
  tallies.push(tally);
}

async function playwright(): Promise<void> {
  banner('e2e');
  const report = `${OUT}/e2e.json`;
  await run(bin('playwright'), ['test', '--reporter=list,json'], { env: { PLAYWRIGHT_JSON_OUTPUT_FILE: report } });
  const json = readJson(report);
  const tally = fromPlaywrightJson('e2e', json);
  if (tally.passed + tally.failed === 0) tally.failed = 1;
  tallies.push(tally);
  digest.push(...failureDigest(json));
}

async function main(): Promise<void> {
  rmSync(OUT, { recursive: true, force: true });
  mkdirSync(OUT, { recursive: true });
  const browser = await prerequisite('browser', async () => {
    await ensureChromium();
    await ensureFirefox();
  });
  const built = await prerequisite('build', async () => {
    banner('build');
    await buildSite();
    await generateWorkerTypes();
  });
  if (built) {
    await typecheck();
    await vitest('unit', 'vitest.unit.config.ts');
    await vitest('worker', 'vitest.worker.config.ts');
    if (browser) await playwright();
  }
  banner('summary');
  for (const t of tallies)
    console.log(
      `  ${t.name}: ${closingLine(t)}${t.flaky ? ` (${t.flaky} flaky: failed once and passed on the retry; see the list above)` : ''}`,
    );
  if (digest.length) console.log(`  e2e failures by reason:\n${digest.map((d) => `    ${d}`).join('\n')}`);
  const sum = total(tallies);
  console.log(closingLine(sum));
  process.exitCode = sum.failed > 0 ? 1 : 0;
}

main().catch((err: unknown) => {
  console.error(err);
  console.log(closingLine(total([...tallies, { name: 'runner', passed: 0, failed: 1, skipped: 0 }])));
  process.exitCode = 1;
});
