import { existsSync } from 'node:fs';
import { run } from './run';

/** Debian's Chromium, the browser every end-to-end test drives. */
export const CHROMIUM = process.env['CHROMIUM_PATH'] ?? '/usr/bin/chromium';
export const INSTALL_CHROMIUM = 'apt-get update && apt-get install -y chromium';

/** Flags that make headless Chromium render WebGL2 on SwiftShader and stay off the network. */
export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-quic',
];

/**
 * Flags that make headless Chromium render WebGL2 on the machine's GPU through ANGLE: Vulkan, or
 * OpenGL ES on EGL. A machine without a usable GPU falls back to SwiftShader all the same, which
 * the render benchmark's --gpu checks for (by the renderer string) and refuses.
 */
export function chromiumGpuArgs(backend: 'vulkan' | 'egl'): string[] {
  const angle =
    backend === 'vulkan'
      ? ['--use-angle=vulkan', '--enable-features=Vulkan', '--disable-vulkan-surface']
      : ['--use-gl=angle', '--use-angle=gl-egl'];
  return [
    '--no-sandbox',
    '--ignore-gpu-blocklist',
    '--enable-gpu',
    ...angle,
    ...CHROMIUM_ARGS.filter((a) => !/swiftshader|no-sandbox/.test(a)),
  ];
}

/** A renderer string that names a software rasteriser, not a GPU. */
export const SOFTWARE_RENDERER = /swiftshader|llvmpipe|softpipe|software|basic render/i;

/**
 * Makes sure the browser is there: installs Debian's package when running as root, otherwise
 * stops with the exact command to run.
 */
export async function ensureChromium(): Promise<void> {
  if (existsSync(CHROMIUM)) return;
  if (process.getuid?.() !== 0) {
    throw new Error(`Chromium is missing at ${CHROMIUM}. Install it with:\n  sudo sh -c '${INSTALL_CHROMIUM}'`);
  }
  console.log(`[tessera] installing Debian's Chromium: ${INSTALL_CHROMIUM}`);
  const env = { DEBIAN_FRONTEND: 'noninteractive' };
  for (const args of [['update'], ['install', '-y', 'chromium']]) {
    const result = await run('apt-get', args, { env });
    if (result.code !== 0) throw new Error(`apt-get ${args.join(' ')} failed (exit ${result.code})`);
  }
  if (!existsSync(CHROMIUM)) throw new Error(`apt-get finished but ${CHROMIUM} is still missing`);
}
