// Entry point of `npm start`, `npm test` and the other package scripts on a fresh clone:
// installs dependencies from the lockfile when node_modules is missing or stale, then runs the
// TypeScript task through tsx. Plain JavaScript on purpose: it must run before anything is installed.
import { spawn, spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const stamp = join(root, 'node_modules', '.tessera-install-stamp');

function lockHash() {
  const hash = createHash('sha256');
  for (const file of ['package.json', 'package-lock.json']) {
    const path = join(root, file);
    if (existsSync(path)) hash.update(readFileSync(path));
  }
  return hash.digest('hex');
}

function ensureDependencies() {
  const wanted = lockHash();
  if (existsSync(stamp) && readFileSync(stamp, 'utf8').trim() === wanted) return;
  const hasLock = existsSync(join(root, 'package-lock.json'));
  const args = hasLock ? ['ci', '--no-audit', '--no-fund'] : ['install', '--no-audit', '--no-fund'];
  console.log(`[tessera] dependencies missing or stale: npm ${args[0]}`);
  const result = spawnSync('npm', args, { cwd: root, stdio: 'inherit' });
  if (result.status !== 0) {
    console.error(`[tessera] npm ${args[0]} failed (exit ${result.status}); fix the error above and run again.`);
    process.exit(result.status ?? 1);
  }
  writeFileSync(stamp, `${lockHash()}\n`);
}

const [task, ...rest] = process.argv.slice(2);
if (!task) {
  console.error('usage: node scripts/bootstrap.mjs <install | task> [args...]');
  process.exit(2);
}
ensureDependencies();
if (task === 'install') process.exit(0);
const tsx = join(root, 'node_modules', '.bin', 'tsx');
// The task knows this process, so what it starts ends if this one is killed (scripts/lib/supervise.ts).
const child = spawn(tsx, [join(root, 'scripts', `${task}.ts`), ...rest], {
  cwd: root,
  stdio: 'inherit',
  env: { ...process.env, TESSERA_BOOTSTRAP_PID: String(process.pid) },
});
// Pass stop signals on, so the task can stop what it started (wrangler dev, browsers) before
// exiting. tsx relays only SIGINT and SIGTERM to the task, so a closed terminal (SIGHUP) is passed
// on as SIGTERM.
for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP']) {
  process.on(signal, () => child.kill(signal === 'SIGHUP' ? 'SIGTERM' : signal));
}
child.on('exit', (code, signal) => process.exit(code ?? (signal ? 1 : 0)));
