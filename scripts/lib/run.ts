import { spawn, type SpawnOptions } from 'node:child_process';
import { ROOT } from './paths';

/** Environment that keeps every Cloudflare and Astro tool off the network (stack.md). */
export const QUIET_ENV: Readonly<Record<string, string>> = {
  WRANGLER_SEND_METRICS: 'false',
  CLOUDFLARE_CF_FETCH_ENABLED: 'false',
  WRANGLER_HIDE_BANNER: 'true',
  ASTRO_TELEMETRY_DISABLED: '1',
};

/** The process environment plus QUIET_ENV and any extra variables. */
export function quietEnv(extra: Record<string, string> = {}): NodeJS.ProcessEnv {
  return { ...process.env, ...QUIET_ENV, ...extra };
}

export interface RunResult {
  code: number;
  output: string;
}

/**
 * Runs a command to completion in the repository root with the quiet environment. Output is shown
 * live unless `capture` is set; the exit code is returned, never thrown.
 */
export function run(
  command: string,
  args: readonly string[],
  options: { capture?: boolean; env?: Record<string, string> } = {},
): Promise<RunResult> {
  const spawnOptions: SpawnOptions = {
    cwd: ROOT,
    env: quietEnv(options.env),
    stdio: options.capture ? ['ignore', 'pipe', 'pipe'] : ['ignore', 'inherit', 'inherit'],
  };
  return new Promise((resolve) => {
    const child = spawn(command, args, spawnOptions);
    let output = '';
    child.stdout?.on('data', (chunk: Buffer) => (output += chunk.toString()));
    child.stderr?.on('data', (chunk: Buffer) => (output += chunk.toString()));
    child.on('error', (err) => resolve({ code: 127, output: `${output}${err.message}\n` }));
    child.on('close', (code) => resolve({ code: code ?? 1, output }));
  });
}

/** Like run, but throws with the command's output when it fails. */
export async function mustRun(command: string, args: readonly string[], options: { env?: Record<string, string> } = {}): Promise<string> {
  const result = await run(command, args, { ...options, capture: true });
  if (result.code !== 0) {
    throw new Error(`${command} ${args.join(' ')} failed (exit ${result.code}):\n${result.output}`);
  }
  return result.output;
}
