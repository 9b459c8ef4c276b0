import { randomBytes } from 'node:crypto';
import { defineConfig } from '@playwright/test';
import { Secret } from 'otpauth';
import { CHROMIUM, CHROMIUM_ARGS } from './scripts/lib/chromium';
import { freePort } from './scripts/lib/dev-server';

// The port is chosen once in the main process; workers inherit it through the environment.
process.env['E2E_PORT'] ??= String(await freePort());
const port = process.env['E2E_PORT'];
// The seeded test account's password, fresh per run, shared with the server and the workers.
process.env['E2E_PASSWORD'] ??= `e2e ${randomBytes(12).toString('base64url')}`;
// The seeded admin's TOTP secret (base32), fresh per run too.
process.env['E2E_TOTP'] ??= new Secret({ size: 20 }).base32;
// The import test's PACS (Orthanc behind nginx, started by the e2e server) and its bearer token.
process.env['E2E_PACS_PORT'] ??= String(await freePort());
process.env['E2E_PACS_TOKEN'] ??= randomBytes(18).toString('base64url');
const baseURL = `http://127.0.0.1:${port}`;

export default defineConfig({
  testDir: 'tests/e2e',
  outputDir: '.test-output/e2e-artifacts',
  // Sized for a busy 2-core machine rendering on SwiftShader (software WebGL), not a quiet one: a
  // viewer test that takes 20 s alone can take three times that beside another heavy process.
  timeout: 180_000,
  expect: { timeout: 30_000 },
  fullyParallel: false,
  workers: 1,
  // One retry, for wrangler dev's sporadic stalled request under load (a static file that never
  // finishes; workers-sdk issues 3942 and 5552). A test that needs it is named as flaky in the summary.
  retries: 1,
  forbidOnly: true,
  reporter: [['list']],
  use: {
    baseURL,
    // A navigation that takes this long has met wrangler dev's stalled request (above): it fails
    // here, and the test's retry runs, instead of waiting out the whole test timeout. A navigation
    // waits only for the page and its scripts and styles (a study's pages and the rendering come
    // after its load event), seconds even on a busy machine; a stalled one never ends, so waiting
    // longer gains nothing and cost each stall 90 s.
    navigationTimeout: 30_000,
    browserName: 'chromium',
    viewport: { width: 800, height: 600 },
    launchOptions: { executablePath: CHROMIUM, args: CHROMIUM_ARGS },
    trace: 'retain-on-failure',
  },
  webServer: {
    command: `node_modules/.bin/tsx scripts/e2e-server.ts ${port}`,
    url: `${baseURL}/api/health`,
    reuseExistingServer: false,
    timeout: 120_000,
    gracefulShutdown: { signal: 'SIGTERM', timeout: 10_000 },
    stdout: 'ignore',
    stderr: 'pipe',
  },
});
