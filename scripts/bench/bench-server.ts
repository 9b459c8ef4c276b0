// What the API benchmarks share: a `wrangler dev` of their own on loopback, with a fresh local D1
// and R2 holding one small CT phantom and the users they need, and sessions signed in through the API.
import { randomBytes } from 'node:crypto';
import { existsSync, rmSync, writeFileSync } from 'node:fs';
import type { Role } from '../../contracts/api/users';
import { addUser, setGrant } from '../admin/users';
import { addDataset } from '../datasets/ingest';
import { ctPhantom } from '../datasets/phantom';
import { freePort, startDevServer, waitForPortFree } from '../lib/dev-server';
import { applyLocalMigrations, buildSite, ensureDevVars, readDevVars } from '../lib/local-setup';
import { fromRoot } from '../lib/paths';
import { localStore, type Store } from '../lib/store';

export interface BenchServer {
  origin: string;
  /** The users' password. */
  password: string;
  datasetId: string;
  /** A session cookie for a user made at the start (each call signs in again: a new session). */
  signIn(username: string): Promise<string>;
  /** Kills the Worker's whole process tree (SIGKILL, no shutdown) and starts it again on the same port and state. */
  crashAndRestart(): Promise<void>;
  stop(): Promise<void>;
}

/** Starts the server with the users (granted the phantom) that a benchmark needs. */
export async function startBenchServer(
  name: string,
  users: Array<{ username: string; role: Role }>,
  log: (...args: unknown[]) => void,
  /** What else the benchmark needs in the database before the server starts. */
  seed?: (store: Store, datasetId: string) => Promise<void>,
): Promise<BenchServer> {
  const port = await freePort();
  const persistTo = fromRoot('.wrangler', `bench-${name}-${port}`);
  rmSync(persistTo, { recursive: true, force: true });
  if (!existsSync(fromRoot('site', 'dist', 'index.html'))) {
    log('[bench] building the site');
    await buildSite();
  }
  ensureDevVars();
  await applyLocalMigrations(persistTo);
  const password = `bench ${randomBytes(12).toString('base64url')}`;
  const store = localStore(persistTo);
  let datasetId: string;
  try {
    const phantom = fromRoot('.wrangler', `bench-${name}-${port}.nrrd`);
    writeFileSync(phantom, ctPhantom([16, 16, 16]));
    datasetId = (await addDataset(store, phantom, { title: 'Bench phantom', description: '' }, { modality: 'CT' })).id;
    rmSync(phantom);
    for (const user of users) {
      await addUser(store, readDevVars()['PASSWORD_PEPPER']!, {
        ...user,
        name: `Dr ${user.username}`,
        email: 'bench@example.org',
        phone: '+41 21 555 00 00',
        password,
      });
      await setGrant(store, user.username, datasetId, true);
    }
    await seed?.(store, datasetId);
  } finally {
    await store.close();
  }
  let server = await startDevServer({ port, persistTo });
  const origin = server.url.replace(/\/$/, '');
  return {
    origin,
    password,
    datasetId,
    async signIn(username) {
      const response = await fetch(`${origin}/api/session`, {
        method: 'POST',
        headers: { Origin: origin, 'Content-Type': 'application/json' },
        body: JSON.stringify({ username, password }),
      });
      if (!response.ok) throw new Error(`sign-in failed: HTTP ${response.status}`);
      // The session cookie among those set (the known-device cookie comes with it).
      return response.headers
        .getSetCookie()
        .find((c) => c.startsWith('__Host-tessera='))!
        .split(';')[0]!;
    },
    async crashAndRestart() {
      await server.kill();
      await waitForPortFree(port);
      server = await startDevServer({ port, persistTo });
    },
    async stop() {
      server.stop();
      await new Promise((r) => setTimeout(r, 500));
      rmSync(persistTo, { recursive: true, force: true });
    },
  };
}

export const percentile = (sorted: readonly number[], p: number) =>
  sorted.length ? sorted[Math.min(sorted.length - 1, Math.ceil((p / 100) * sorted.length) - 1)]! : Number.NaN;
