import { type ChildProcess, spawn } from 'node:child_process';
import { createServer, type Server } from 'node:net';
import { afterEach, describe, expect, it } from 'vitest';
import { assertPortFree, freePort, PortTaken } from '../../../../scripts/lib/dev-server';
import { fromRoot } from '../../../../scripts/lib/paths';
import { alive } from './alive';

/** Waits until `pid` is gone; false when it is still there after a minute (a busy machine gets its time). */
async function gone(pid: number): Promise<boolean> {
  for (let i = 0; i < 600; i++) {
    if (!alive(pid)) return true;
    await new Promise((resolve) => setTimeout(resolve, 100));
  }
  return false;
}

const started: Array<{ task: ChildProcess; child?: number }> = [];

/** Runs the fixture task as `npm start` runs its task (through bootstrap and tsx), or through tsx alone; resolves with its child's pid. */
function holdSupervised(via: 'bootstrap' | 'tsx', env: Record<string, string> = {}): Promise<{ task: ChildProcess; child: number }> {
  const [command, args] =
    via === 'bootstrap'
      ? [process.execPath, [fromRoot('scripts', 'bootstrap.mjs'), '../tests/unit/scripts/lib/fixtures/hold-supervised']]
      : [fromRoot('node_modules', '.bin', 'tsx'), [fromRoot('tests', 'unit', 'scripts', 'lib', 'fixtures', 'hold-supervised.ts')]];
  const task = spawn(command, args, { cwd: fromRoot(), stdio: ['ignore', 'pipe', 'inherit'], env: { ...process.env, ...env } });
  const entry: { task: ChildProcess; child?: number } = { task };
  started.push(entry);
  return new Promise((resolve, reject) => {
    let text = '';
    task.stdout!.on('data', (chunk: Buffer) => {
      text += chunk.toString();
      const match = /child (\d+)/.exec(text);
      if (match) {
        entry.child = Number(match[1]);
        resolve({ task, child: entry.child });
      }
    });
    task.once('exit', (code) => reject(new Error(`the task ended (${code}) before it said its child`)));
  });
}

afterEach(() => {
  for (const { task, child } of started.splice(0)) {
    task.kill('SIGKILL');
    if (child && alive(child)) process.kill(child, 'SIGKILL');
  }
});

describe('a supervised child (wrangler dev under npm start, the tests and the benchmarks)', { timeout: 120_000 }, () => {
  it('ends when npm start’s terminal closes (SIGHUP to the bootstrap), which tsx does not pass on', async () => {
    const { task, child } = await holdSupervised('bootstrap');
    expect(alive(child)).toBe(true);
    task.kill('SIGHUP');
    expect(await gone(child)).toBe(true);
  });

  it('ends when the bootstrap is killed with SIGKILL, which no handler sees', async () => {
    const { task, child } = await holdSupervised('bootstrap');
    task.kill('SIGKILL');
    expect(await gone(child)).toBe(true);
  });

  it('ends when the task itself is killed with SIGKILL, and signals none of the task’s owners', async () => {
    // A stand-in for the bootstrap (or a test run) that started the task: it must live on.
    const owner = spawn('sleep', ['600'], { stdio: 'ignore' });
    try {
      const { task, child } = await holdSupervised('tsx', { TESSERA_BOOTSTRAP_PID: String(owner.pid) });
      task.kill('SIGKILL');
      expect(await gone(child)).toBe(true);
      await new Promise((resolve) => setTimeout(resolve, 1000));
      expect(alive(owner.pid!)).toBe(true);
    } finally {
      owner.kill('SIGKILL');
    }
  });
});

describe('a port already taken', () => {
  let holder: Server | undefined;
  afterEach(() => holder?.close());

  it('is said in one plain line naming the port and PORT=', async () => {
    const port = await freePort();
    await assertPortFree(port);
    holder = createServer();
    await new Promise<void>((resolve) => holder!.listen(port, '127.0.0.1', resolve));
    const refused = await assertPortFree(port).catch((err: unknown) => err);
    expect(refused).toBeInstanceOf(PortTaken);
    expect((refused as Error).message).toBe(
      `port ${port} is in use (another Tessera, or another program); stop it, or choose another port with PORT=<number>`,
    );
  });
});
