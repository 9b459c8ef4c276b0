import { describe, expect, it } from 'vitest';
import { closingLine, fromPlaywrightJson, fromVitestJson, total } from '../../../../scripts/lib/tally';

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

  it('sums runners into the one closing line', () => {
    const sum = total([
      { name: 'a', passed: 2, failed: 0, skipped: 0 },
      { name: 'b', passed: 5, failed: 1, skipped: 0 },
    ]);
    expect(closingLine(sum)).toBe('7 passed, 1 failed');
    expect(closingLine({ ...sum, skipped: 2 })).toBe('7 passed, 1 failed, 2 skipped');
  });
});
