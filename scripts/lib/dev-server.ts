import { createServer } from 'node:net';
import { bin, ROOT } from './paths';
import { quietEnv } from './run';
import { signalGroup, spawnSupervised, stopGroup } from './supervise';

export interface DevServer {
  url: string;
  stop(): void;
  /** Ends the whole process tree at once with SIGKILL, as a crash would (the chaos benchmark); resolves when it is gone. */
  kill(): Promise<void>;
  /** Resolves when wrangler has exited, stopped or on its own (lib/keep-running.ts starts it again then). */
  exited: Promise<void>;
}

/** Asks the kernel for a free loopback port. */
export function freePort(): Promise<number> {
  return new Promise((resolve, reject) => {
    const server = createServer();
    server.once('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const address = server.address();
      const port = typeof address === 'object' && address ? address.port : 0;
      server.close(() => resolve(port));
    });
  });
}

/** Polls `url` until it answers 200 or the deadline passes. */
export async function waitForOk(url: string, timeoutMs: number): Promise<void> {
  const deadline = Date.now() + timeoutMs;
  let last = 'no answer';
  while (Date.now() < deadline) {
    try {
      // A request the server never answers (a cold start's first asset) is tried again, not waited on.
      const response = await fetch(url, { signal: AbortSignal.timeout(10_000) });
      if (response.ok) return;
      last = `HTTP ${response.status}`;
    } catch (err) {
      last = (err as Error).message;
    }
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error(`${url} did not become ready within ${timeoutMs} ms (${last})`);
}

/** A port someone else holds: said in one plain line, never workerd's stack. */
export class PortTaken extends Error {
  override name = 'PortTaken';
  constructor(readonly port: number) {
    super(`port ${port} is in use (another Tessera, or another program); stop it, or choose another port with PORT=<number>`);
  }
}

/** Waits (up to `timeoutMs`) for a port that a killed server's processes still hold as they go. */
export async function waitForPortFree(port: number, timeoutMs = 30_000): Promise<void> {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    try {
      return await assertPortFree(port);
    } catch (err) {
      if (!(err instanceof PortTaken) || Date.now() > deadline) throw err;
      await new Promise((resolve) => setTimeout(resolve, 200));
    }
  }
}

/** Resolves when 127.0.0.1:`port` is free to listen on; PortTaken when it is not. */
export function assertPortFree(port: number): Promise<void> {
  return new Promise((resolve, reject) => {
    const probe = createServer();
    probe.once('error', (err: NodeJS.ErrnoException) => reject(err.code === 'EADDRINUSE' ? new PortTaken(port) : err));
    probe.listen(port, '127.0.0.1', () => probe.close(() => resolve()));
  });
}

/**
 * Starts `wrangler dev` on 127.0.0.1, supervised (lib/supervise.ts): in its own process group, so
 * that stop() ends workerd too, and ended with this task however the task ends. The one way
 * `npm start`, the e2e server and every benchmark start a server. `inherit` shows its output
 * (npm start); otherwise it is discarded (tests).
 */
export async function startDevServer(options: {
  port: number;
  persistTo?: string;
  inherit?: boolean;
  /** Variables over wrangler.toml's [vars] (the e2e server's PACS_ORIGINS). */
  vars?: Record<string, string>;
}): Promise<DevServer> {
  await assertPortFree(options.port);
  const args = ['dev', '--ip', '127.0.0.1', '--port', String(options.port), '--show-interactive-dev-session=false'];
  if (options.persistTo) args.push('--persist-to', options.persistTo);
  for (const [name, value] of Object.entries(options.vars ?? {})) args.push('--var', `${name}:${value}`);
  // Tests take their own inspector port too, so they can run beside `npm start` or another run.
  if (!options.inherit) args.push('--log-level', 'warn', '--inspector-port', String(await freePort()));
  const child = spawnSupervised(bin('wrangler'), args, {
    cwd: ROOT,
    env: quietEnv(),
    stdio: options.inherit ? ['ignore', 'inherit', 'inherit'] : ['ignore', 'ignore', 'inherit'],
  });
  const stop = () => stopGroup(child);
  // When wrangler ends, on its own too, what it started (workerd) ends with it: its group goes at once.
  const exited = new Promise<void>((resolve) => {
    const end = () => {
      if (child.pid !== undefined) signalGroup(child.pid, 'SIGKILL');
      resolve();
    };
    if (child.exitCode !== null || child.signalCode !== null) end();
    else child.once('exit', end);
  });
  const kill = async () => {
    stopGroup(child, 'SIGKILL');
    await exited;
  };
  const url = `http://127.0.0.1:${options.port}`;
  try {
    await waitForOk(`${url}/api/health`, 60_000);
    // The static site too (served by the assets layer, not the Worker): its first page, warmed before anyone asks.
    await waitForOk(`${url}/`, 60_000);
  } catch (err) {
    stop();
    throw err;
  }
  return { url, stop, kill, exited };
}
