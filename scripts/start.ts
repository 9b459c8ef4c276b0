// `npm start`: sets up and runs Tessera locally on Miniflare/workerd with local D1 and R2.
import { assertPortFree, type DevServer, startDevServer } from './lib/dev-server';
import { seedDemoUsers } from './admin/demo';
import { totpCode } from '../worker/src/auth/totp';
import { seedSamples } from './datasets/samples';
import { applyLocalMigrations, buildSite, ensureDevVars, generateWorkerTypes, readDevVars } from './lib/local-setup';
import { localStore, type Store } from './lib/store';

const PORT = Number(process.env['PORT'] ?? 8787);

/** What is running now, for the stop handlers: set from the very start, so a stop during the build or the seeding ends cleanly too. */
const running: { server?: DevServer; store?: Store } = {};

function stop(): void {
  running.server?.stop();
  void (running.store?.close() ?? Promise.resolve()).catch(() => undefined).finally(() => process.exit(0));
}
for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP'] as const) process.on(signal, stop);

async function main(): Promise<void> {
  // A taken port is said at once, before a minute of building.
  await assertPortFree(PORT);
  console.log('[tessera] building the site');
  await buildSite();
  await generateWorkerTypes();
  const written = ensureDevVars();
  if (written.length) console.log(`[tessera] wrote fresh random secrets to .dev.vars: ${written.join(', ')}`);
  console.log('[tessera] applying migrations to local D1');
  await applyLocalMigrations();
  const store = localStore();
  running.store = store;
  let accounts;
  try {
    const added = await seedSamples(store);
    for (const title of added) console.log(`[tessera] seeded dataset: ${title}`);
    const vars = readDevVars();
    accounts = await seedDemoUsers(store, { pepper: vars['PASSWORD_PEPPER']!, totpKey: vars['TOTP_KEY']! });
  } finally {
    await store.close();
    delete running.store;
  }
  const server = await startDevServer({ port: PORT, inherit: true });
  running.server = server;
  console.log(`\n[tessera] running at ${server.url}/  (health: ${server.url}/api/health)`);
  console.log('[tessera] demo accounts (local only; kept in .wrangler/demo-accounts.json):');
  for (const a of accounts) {
    console.log(
      `  ${a.role.padEnd(9)} ${a.username.padEnd(15)} password ${a.password}${a.totpSecret ? `  TOTP secret ${a.totpSecret} (code now: ${totpCode(a.totpSecret)})` : ''}`,
    );
  }
  console.log('[tessera] press Ctrl+C to stop');
}

main().catch((err: unknown) => {
  console.error(`[tessera] could not start: ${(err as Error).message}`);
  process.exit(1);
});
