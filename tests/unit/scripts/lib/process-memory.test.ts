import { spawn } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { peakWhile, residentBytes, residentByKind } from '../../../../scripts/lib/process-memory';

// The render benchmark reports Chromium's peak memory this way; here it watches this very process.
describe.runIf(process.platform === 'linux')('process memory from /proc', () => {
  it("reads this process's resident memory, and nothing for a name no process has", () => {
    const own = residentBytes(/./, process.pid);
    expect(own).toBeGreaterThan(0.5 * process.memoryUsage().rss);
    expect(own).toBeLessThan(2 * process.memoryUsage().rss);
    expect(residentBytes(/^no-such-process-name$/)).toBe(0);
    // A process with no Chromium --type= switch is its command name's kind.
    const kinds = residentByKind(/./, process.pid);
    expect([...kinds.keys()]).toEqual([readFileSync(`/proc/${process.pid}/comm`, 'utf8').trim()]);
    expect([...kinds.values()][0]).toBeGreaterThan(0.5 * process.memoryUsage().rss);
  });

  it('names a Chromium child by its --type= switch', async () => {
    // A process that bears the switch as Chromium's renderers do (here as a script's argument).
    const child = spawn(process.execPath, ['-e', 'setInterval(() => {}, 1000)', '--type=renderer'], { stdio: 'ignore' });
    try {
      await new Promise((resolve) => child.once('spawn', resolve));
      const kinds = residentByKind(/./, child.pid);
      expect([...kinds.keys()]).toEqual(['renderer']);
      expect(kinds.get('renderer')).toBeGreaterThan(0);
    } finally {
      child.kill();
    }
  });

  it('catches the peak of memory taken and given back while the work runs', async () => {
    const { result, peakBytes, peakParts } = await peakWhile(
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
    // All of it in this one process, whose kind is its command name.
    expect(Object.values(peakParts)).toHaveLength(1);
    expect(Object.values(peakParts)[0]).toBe(peakBytes);
  });
});
