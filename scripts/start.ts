// `npm start`: sets up and runs Tessera locally on Miniflare/workerd with local D1 and R2.
import { startDevServer } from './lib/dev-server';
import { seedDemoUsers } from './admin/demo';
import { totpCode } from '../worker/src/auth/totp';
import { seedSamples } from './datasets/samples';
import { applyLocalMigrations, buildSite, ensureDevVars, generateWorkerTypes, readDevVars } from './lib/local-setup';
import { localStore } from './lib/store';

const PORT = Number(process.env['PORT'] ?? 8787);

async function main(): Promise<void> {
  console.log('[tessera] building the site');
  await buildSite();
  await generateWorkerTypes();
  const written = ensureDevVars();
  if (written.length) console.log(`[tessera] wrote fresh random secrets to .dev.vars: ${written.join(', ')}`);
  console.log('[tessera] applying migrations to local D1');
  await applyLocalMigrations();
  const store = localStore();
  let accounts;
  try {
    const added = await seedSamples(store);
    for (const title of added) console.log(`[tessera] seeded dataset: ${title}`);
    const vars = readDevVars();
    accounts = await seedDemoUsers(store, { pepper: vars['PASSWORD_PEPPER']!, totpKey: vars['TOTP_KEY']! });
  } finally {
    await store.close();
  }
  const server = await startDevServer({ port: PORT, inherit: true });
  console.log(`\n[tessera] running at ${server.url}/  (health: ${server.url}/api/health)`);
  console.log('[tessera] demo accounts (local only; kept in .wrangler/demo-accounts.json):');
  for (const a of accounts) {
    console.log(
      `  ${a.role.padEnd(9)} ${a.username.padEnd(15)} password ${a.password}${a.totpSecret ? `  TOTP secret ${a.totpSecret} (code now: ${totpCode(a.totpSecret)})` : ''}`,
    );
  }
  console.log('[tessera] press Ctrl+C to stop');
  const stop = () => {
    server.stop();
    process.exit(0);
  };
  process.on('SIGINT', stop);
  process.on('SIGTERM', stop);
  process.on('SIGHUP', stop);
}

main().catch((err: unknown) => {
  console.error(`[tessera] could not start: ${(err as Error).message}`);
  process.exit(1);
});
