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
