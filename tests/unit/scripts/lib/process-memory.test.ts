import { describe, expect, it } from 'vitest';
import { peakWhile, residentBytes } from '../../../../scripts/lib/process-memory';

// The render benchmark reports Chromium's peak memory this way; here it watches this very process.
describe.runIf(process.platform === 'linux')('process memory from /proc', () => {
  it("reads this process's resident memory, and nothing for a name no process has", () => {
    const own = residentBytes(/./, process.pid);
    expect(own).toBeGreaterThan(0.5 * process.memoryUsage().rss);
    expect(own).toBeLessThan(2 * process.memoryUsage().rss);
    expect(residentBytes(/^no-such-process-name$/)).toBe(0);
  });

  it('catches the peak of memory taken and given back while the work runs', async () => {
    const { result, peakBytes } = await peakWhile(
      /./,
      async () => {
        const block = Buffer.alloc(256 * 1024 * 1024, 1);
        await new Promise((resolve) => setTimeout(resolve, 300));
        return block.length;
      },
      20,
      process.pid,
    );
    expect(result).toBe(256 * 1024 * 1024);
    expect(peakBytes).toBeGreaterThan(200 * 1024 * 1024);
  });
});
