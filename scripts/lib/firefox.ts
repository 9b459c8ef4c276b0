import { spawn, type ChildProcess } from 'node:child_process';
import { existsSync } from 'node:fs';
import { run } from './run';

/** Debian's Firefox ESR, for the cross-browser smoke test, and the X server it needs for WebGL2. */
export const FIREFOX = process.env['FIREFOX_PATH'] ?? '/usr/bin/firefox-esr';
const PACKAGES = ['firefox-esr', 'xvfb', 'xauth'];
export const INSTALL_FIREFOX = `apt-get update && apt-get install -y --no-install-recommends ${PACKAGES.join(' ')}`;

/** Installs Firefox ESR and Xvfb from Debian when running as root; otherwise says how. */
export async function ensureFirefox(): Promise<void> {
  if (existsSync(FIREFOX) && existsSync('/usr/bin/Xvfb')) return;
  if (process.getuid?.() !== 0) {
    throw new Error(`Firefox ESR or Xvfb is missing. Install them with:\n  sudo sh -c '${INSTALL_FIREFOX}'`);
  }
  console.log(`[tessera] installing Debian's Firefox ESR and Xvfb: ${INSTALL_FIREFOX}`);
  const env = { DEBIAN_FRONTEND: 'noninteractive' };
  for (const args of [['update'], ['install', '-y', '--no-install-recommends', ...PACKAGES]]) {
    const result = await run('apt-get', args, { env });
    if (result.code !== 0) throw new Error(`apt-get ${args.join(' ')} failed (exit ${result.code})`);
  }
}

/**
 * A private X display (Xvfb picks a free number and tells us through -displayfd): headless Firefox
 * renders WebGL2 with Mesa's llvmpipe only when a display exists.
 */
export function startXvfb(): Promise<{ display: string; stop(): void }> {
  return new Promise((resolve, reject) => {
    const child: ChildProcess = spawn('Xvfb', ['-displayfd', '3', '-screen', '0', '1280x1024x24', '-nolisten', 'tcp'], {
      stdio: ['ignore', 'ignore', 'pipe', 'pipe'],
    });
    let text = '';
    const timer = setTimeout(() => {
      child.kill();
      reject(new Error('Xvfb did not start within 10 s'));
    }, 10_000);
    child.once('error', (err) => {
      clearTimeout(timer);
      reject(err);
    });
    child.stdio[3]!.on('data', (chunk: Buffer) => {
      text += chunk.toString();
      const match = /(\d+)\s*$/.exec(text);
      if (match && text.includes('\n')) {
        clearTimeout(timer);
        resolve({ display: `:${match[1]}`, stop: () => child.kill() });
      }
    });
  });
}
