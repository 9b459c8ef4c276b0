import { type ChildProcess, spawn } from 'node:child_process';
import { afterEach, describe, expect, it } from 'vitest';
import { keepRunning } from '../../../../scripts/lib/keep-running';
import { alive } from './alive';

const children: ChildProcess[] = [];
afterEach(() => {
  for (const child of children.splice(0)) child.kill('SIGKILL');
});

/** A real process standing in for a server: it ends on its own after `ms`, or never (0). */
function server(ms: number) {
  const child = spawn(process.execPath, ['-e', ms ? `setTimeout(() => process.exit(3), ${ms})` : 'setInterval(() => {}, 1000)'], {
    stdio: 'ignore',
  });
  children.push(child);
  const exited = new Promise<void>((resolve) => child.once('exit', () => resolve()));
  return Promise.resolve({ pid: child.pid!, exited, stop: () => void child.kill('SIGTERM') });
}

const until = async (ok: () => boolean) => {
  for (let i = 0; i < 600 && !ok(); i++) await new Promise((resolve) => setTimeout(resolve, 100));
  return ok();
};

describe('a server kept running (the e2e server’s wrangler dev)', { timeout: 120_000 }, () => {
  it('is started again each time it ends on its own, and not after it is stopped', async () => {
    // Ends twice on its own, then stays.
    const lives = [200, 200, 0];
    const restarted: number[] = [];
    const kept = await keepRunning(() => server(lives.shift() ?? 0), { restarts: 3, onRestart: (n) => restarted.push(n) });
    expect(await until(() => restarted.length === 2 && lives.length === 0)).toBe(true);
    const last = kept.current();
    expect(await until(() => alive(last.pid))).toBe(true);
    kept.stop();
    await last.exited;
    await new Promise((resolve) => setTimeout(resolve, 300));
    expect(restarted).toEqual([1, 2]);
    expect(kept.current()).toBe(last);
    expect(alive(last.pid)).toBe(false);
  });

  it('gives up after as many restarts as it was allowed, and when a restart fails', async () => {
    const given: string[] = [];
    await keepRunning(() => server(100), { restarts: 2, onGiveUp: (err) => given.push((err as Error).message) });
    expect(await until(() => given.length === 1)).toBe(true);
    expect(given).toEqual(['the server ended 3 times']);

    let starts = 0;
    const failed: unknown[] = [];
    await keepRunning(() => (++starts === 1 ? server(100) : Promise.reject(new Error('port 8787 is in use'))), {
      restarts: 3,
      onGiveUp: (err) => failed.push(err),
    });
    expect(await until(() => failed.length === 1)).toBe(true);
    expect((failed[0] as Error).message).toBe('port 8787 is in use');
    expect(starts).toBe(2);
  });
});
