// `npm start`: sets up and runs Tessera locally on Miniflare/workerd with local D1 and R2.
import { startDevServer } from './lib/dev-server';
import { seedSamples } from './datasets/samples';
import { applyLocalMigrations, buildSite, ensureDevVars, generateWorkerTypes } from './lib/local-setup';
import { localStore } from './lib/store';

const PORT = Number(process.env['PORT'] ?? 8787);

async function main(): Promise<void> {
  console.log('[tessera] building the site');
  await buildSite();
  await generateWorkerTypes();
  if (ensureDevVars()) console.log('[tessera] wrote .dev.vars with fresh random secrets');
  console.log('[tessera] applying migrations to local D1');
  await applyLocalMigrations();
  const store = localStore();
  try {
    const added = await seedSamples(store);
    for (const title of added) console.log(`[tessera] seeded dataset: ${title}`);
  } finally {
    await store.close();
  }
  const server = await startDevServer({ port: PORT, inherit: true });
  console.log(`\n[tessera] running at ${server.url}/  (health: ${server.url}/api/health)`);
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
