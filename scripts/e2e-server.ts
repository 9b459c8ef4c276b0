// Started by playwright.config.ts: a wrangler dev on a fresh local D1/R2 of its own, so end-to-end
// tests never touch the state of `npm start`. Stops wrangler and removes that state on SIGTERM.
import { rmSync } from 'node:fs';
import { startDevServer } from './lib/dev-server';
import { applyLocalMigrations, ensureDevVars } from './lib/local-setup';
import { fromRoot } from './lib/paths';

const port = Number(process.argv[2]);
if (!Number.isInteger(port) || port <= 0) {
  console.error('usage: tsx scripts/e2e-server.ts <port>');
  process.exit(2);
}
const persistTo = fromRoot('.wrangler', `e2e-${port}`);
rmSync(persistTo, { recursive: true, force: true });
ensureDevVars();
await applyLocalMigrations(persistTo);
const server = await startDevServer({ port, persistTo });
console.log(`e2e server ready at ${server.url}`);
const stop = () => {
  server.stop();
  setTimeout(() => {
    rmSync(persistTo, { recursive: true, force: true });
    process.exit(0);
  }, 500);
};
for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP'] as const) process.on(signal, stop);
setInterval(() => undefined, 1 << 30);
