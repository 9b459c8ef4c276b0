import { describe, expect, it } from 'vitest';
import { closingLine, failureDigest, fromPlaywrightJson, fromVitestJson, total } from '../../../../scripts/lib/tally';

describe('test tallies', () => {
  it('reads Vitest JSON counts', () => {
    expect(fromVitestJson('unit', { numPassedTests: 7, numFailedTests: 1, numPendingTests: 2, numTodoTests: 0 })).toEqual({
      name: 'unit',
      passed: 7,
      failed: 1,
      skipped: 2,
    });
  });

  it('counts a Vitest file that failed to load as a failure', () => {
    expect(fromVitestJson('unit', { numPassedTests: 3, numFailedTests: 0, numFailedTestSuites: 1 }).failed).toBe(1);
  });

  it('counts a flaky Playwright test as passed but names it, and global errors as failures', () => {
    expect(fromPlaywrightJson('e2e', { stats: { expected: 4, unexpected: 0, flaky: 1, skipped: 0 } })).toEqual({
      name: 'e2e',
      passed: 5,
      failed: 0,
      skipped: 0,
      flaky: 1,
    });
    expect(fromPlaywrightJson('e2e', { stats: { expected: 4, unexpected: 2, flaky: 0, skipped: 0 } })).toEqual({
      name: 'e2e',
      passed: 4,
      failed: 2,
      skipped: 0,
    });
    expect(fromPlaywrightJson('e2e', { stats: { expected: 0, unexpected: 0 }, errors: [{ message: 'webServer' }] }).failed).toBe(1);
  });

  it('names why end-to-end tests failed, one line a reason, most frequent first, with the first test each failed', () => {
    const failed = (title: string, message: string, status = 'unexpected') => ({
      title,
      file: 'a.spec.ts',
      line: 3,
      tests: [{ status, results: [{ error: { message: 'first try' } }, { error: { message } }] }],
    });
    const report = {
      errors: [],
      suites: [
        {
          specs: [
            failed('one', '\u001b[31mError: browserType.launch: Executable doesn’t exist\u001b[39m\nstack…'),
            failed('ok', 'x', 'expected'),
          ],
          suites: [
            {
              specs: [
                failed('two', 'Error: browserType.launch: Executable doesn’t exist\nother stack'),
                failed('three', 'Timed out 30000ms'),
              ],
            },
          ],
        },
      ],
    };
    expect(failureDigest(report)).toEqual([
      '2 × Error: browserType.launch: Executable doesn’t exist (first: a.spec.ts:3 one)',
      '1 × Timed out 30000ms (first: a.spec.ts:3 three)',
    ]);
    expect(failureDigest({ errors: [{ message: 'Error: Timed out waiting 120000ms from config.webServer.' }] })).toEqual([
      '1 × Error: Timed out waiting 120000ms from config.webServer. (first: the run itself)',
    ]);
    expect(failureDigest({ suites: [{ specs: [failed('ok', 'x', 'expected')] }] })).toEqual([]);
  });

  it('sums runners into the one closing line', () => {
    const sum = total([
      { name: 'a', passed: 2, failed: 0, skipped: 0 },
      { name: 'b', passed: 5, failed: 1, skipped: 0 },
    ]);
    expect(closingLine(sum)).toBe('7 passed, 1 failed');
    expect(closingLine({ ...sum, skipped: 2 })).toBe('7 passed, 1 failed, 2 skipped');
  });
});
