/** Passed and failed counts of one runner, or of the whole suite. */
export interface Tally {
  name: string;
  passed: number;
  failed: number;
  skipped: number;
  /** Tests that failed once and passed on the retry (Playwright), included in passed. */
  flaky?: number;
}

/** Counts from a Vitest `--reporter=json` file (Jest-compatible shape). */
export function fromVitestJson(name: string, report: unknown): Tally {
  const r = report as {
    numPassedTests?: number;
    numFailedTests?: number;
    numPendingTests?: number;
    numTodoTests?: number;
    success?: boolean;
    numFailedTestSuites?: number;
  };
  const failedSuites = r.numFailedTestSuites ?? 0;
  return {
    name,
    passed: r.numPassedTests ?? 0,
    // A suite that fails to load has no failed tests of its own; count it so it cannot pass silently.
    failed: (r.numFailedTests ?? 0) + (r.numFailedTests === 0 && failedSuites > 0 ? failedSuites : 0),
    skipped: (r.numPendingTests ?? 0) + (r.numTodoTests ?? 0),
  };
}

/** Counts from a Playwright JSON report's `stats`. Flaky tests passed on retry; they count as failed. */
/**
 * Playwright's JSON counts. A flaky test (failed, then passed on its one retry) counts as passed
 * and is reported separately, so the summary names it; a global error counts as a failure.
 */
export function fromPlaywrightJson(name: string, report: unknown): Tally {
  const stats = (report as { stats?: { expected?: number; unexpected?: number; flaky?: number; skipped?: number } }).stats ?? {};
  const errors = (report as { errors?: unknown[] }).errors ?? [];
  return {
    name,
    passed: (stats.expected ?? 0) + (stats.flaky ?? 0),
    failed: (stats.unexpected ?? 0) + (stats.unexpected ? 0 : errors.length),
    skipped: stats.skipped ?? 0,
    ...(stats.flaky ? { flaky: stats.flaky } : {}),
  };
}

/** Sums the runners' tallies. */
export function total(tallies: readonly Tally[]): Tally {
  return tallies.reduce(
    (sum, t) => ({ name: 'total', passed: sum.passed + t.passed, failed: sum.failed + t.failed, skipped: sum.skipped + t.skipped }),
    { name: 'total', passed: 0, failed: 0, skipped: 0 },
  );
}

/** The one closing line the CI reads: `N passed, N failed` (with `, N skipped` when any were). */
export function closingLine(sum: Tally): string {
  return `${sum.passed} passed, ${sum.failed} failed${sum.skipped ? `, ${sum.skipped} skipped` : ''}`;
}

interface PlaywrightSuite {
  title?: string;
  suites?: PlaywrightSuite[];
  specs?: Array<{
    title: string;
    file?: string;
    line?: number;
    tests?: Array<{ status?: string; results?: Array<{ error?: { message?: string }; errors?: Array<{ message?: string }> }> }>;
  }>;
}

/**
 * The distinct reasons a Playwright run's tests failed, first lines only (colour codes taken out),
 * each with how many tests it failed and the first of them, and the run's own errors (a web server
 * that did not start): what the end of a long log should say when many tests fail for one cause.
 */
export function failureDigest(report: unknown, most = 5): string[] {
  const reasons = new Map<string, { count: number; first: string }>();
  const add = (message: string | undefined, where: string) => {
    // biome-ignore lint/suspicious/noControlCharactersInRegex: ANSI colour codes in Playwright's messages
    const line =
      (message ?? 'no message')
        .replace(/\u001b\[[0-9;]*m/g, '')
        .split('\n')
        .find((l) => l.trim()) ?? 'no message';
    const key = line.trim().slice(0, 300);
    const seen = reasons.get(key);
    if (seen) seen.count++;
    else reasons.set(key, { count: 1, first: where });
  };
  for (const error of (report as { errors?: Array<{ message?: string }> }).errors ?? []) add(error.message, 'the run itself');
  const walk = (suite: PlaywrightSuite) => {
    for (const spec of suite.specs ?? [])
      for (const test of spec.tests ?? []) {
        if (test.status !== 'unexpected') continue;
        const last = test.results?.at(-1);
        add(last?.error?.message ?? last?.errors?.[0]?.message, `${spec.file ?? ''}:${spec.line ?? ''} ${spec.title}`);
      }
    for (const inner of suite.suites ?? []) walk(inner);
  };
  for (const suite of (report as { suites?: PlaywrightSuite[] }).suites ?? []) walk(suite);
  return [...reasons.entries()]
    .sort((a, b) => b[1].count - a[1].count)
    .slice(0, most)
    .map(([reason, { count, first }]) => `${count} × ${reason} (first: ${first})`);
}
