import { randomBytes } from 'node:crypto';
import { appendFileSync, existsSync, readFileSync, writeFileSync } from 'node:fs';
import { bin, fromRoot } from './paths';
import { mustRun } from './run';

/** The secrets wrangler.toml requires; `.dev.vars` gives each a fresh random value locally. */
export const SECRET_NAMES = ['PASSWORD_PEPPER', 'MONTAGE_URL_KEY', 'TOTP_KEY', 'DEVICE_KEY'] as const;

const HEADER = '# Local secrets for wrangler dev, made by scripts/lib/local-setup.ts. Never commit.\n';
const freshLine = (name: string) => `${name}=${randomBytes(32).toString('base64url')}`;

/**
 * Makes `.dev.vars` with fresh random 256-bit secrets, or adds to an existing one the secrets it
 * lacks (a checkout made before a secret was added), keeping the values it has. Returns the names
 * it wrote (none when nothing was missing).
 */
export function ensureDevVars(path = fromRoot('.dev.vars')): string[] {
  if (!existsSync(path)) {
    writeFileSync(path, `${HEADER}${SECRET_NAMES.map(freshLine).join('\n')}\n`, { mode: 0o600 });
    return [...SECRET_NAMES];
  }
  const present = readDevVars(path);
  const missing = SECRET_NAMES.filter((name) => !present[name]);
  if (missing.length) {
    const text = readFileSync(path, 'utf8');
    appendFileSync(path, `${text.endsWith('\n') || text === '' ? '' : '\n'}${missing.map(freshLine).join('\n')}\n`);
  }
  return missing;
}

/** The values in `.dev.vars` (KEY=VALUE lines; # comments). */
export function readDevVars(path = fromRoot('.dev.vars')): Record<string, string> {
  const values: Record<string, string> = {};
  for (const line of readFileSync(path, 'utf8').split('\n')) {
    const match = /^([A-Z0-9_]+)=(.*)$/.exec(line.trim());
    if (match) values[match[1]!] = match[2]!;
  }
  return values;
}

/** Builds the static site into site/dist. */
export async function buildSite(): Promise<void> {
  await mustRun(bin('astro'), ['build', '--root', 'site', '--silent']);
}

/** Generates worker/worker-configuration.d.ts (the `Env` type) from wrangler.toml. */
export async function generateWorkerTypes(): Promise<void> {
  await mustRun(bin('wrangler'), ['types', 'worker/worker-configuration.d.ts']);
}

/** Applies the D1 migrations to the local database (optionally under another persistence folder). */
export async function applyLocalMigrations(persistTo?: string): Promise<void> {
  const args = ['d1', 'migrations', 'apply', 'DB', '--local'];
  if (persistTo) args.push('--persist-to', persistTo);
  await mustRun(bin('wrangler'), args, { env: { CI: 'true' } });
}
