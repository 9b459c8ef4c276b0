import { expect, type Browser, type BrowserContext, type Cookie, type Page } from '@playwright/test';
import { Secret, TOTP } from 'otpauth';

export const PASSWORD = process.env['E2E_PASSWORD']!;
export const CLINICIAN = { username: 'e2e-clinician', name: 'Dr E2E', email: 'e2e.clinician@example.org', phone: '+41 21 555 77 88' };
export const VIEWER = { username: 'e2e-viewer', email: 'e2e.viewer@example.org' };

/**
 * The cookies of each user's last sign-in in this worker, so a later test signs that user in by
 * its session rather than the form again (a password check, and for an admin a TOTP code that
 * works once: a fresh admin sign-in within a minute of two others waits for the next 30-second
 * step). A session the server no longer honours (ended, expired) brings the sign-in form, and the
 * form follows. The sign-in itself is tested through the form (viewer.spec.ts, admin.spec.ts).
 */
const sessions = new Map<string, Cookie[]>();

/** Puts this worker's session of `username` in the page's context: true when the server still takes it (the page is on the dataset list). */
async function resumeSession(page: Page, username: string): Promise<boolean> {
  const kept = sessions.get(username);
  if (!kept) return false;
  await page.context().addCookies(kept);
  // Not waiting for the load event: signed in, the list's thumbnails (each a request to the
  // Worker) would hold it, and each is another chance of wrangler dev's stalled request.
  await page.goto('/', { waitUntil: 'domcontentloaded' });
  const inside = page.getByRole('heading', { name: 'Your datasets' });
  await expect(inside.or(page.getByRole('heading', { name: 'Sign in' }))).toBeVisible();
  if (await inside.isVisible()) return true;
  sessions.delete(username);
  return false;
}

/** Keeps the page's session of `username` for the worker's later tests. */
async function keepSession(page: Page, username: string): Promise<void> {
  sessions.set(username, await page.context().cookies());
}

/** Signs in a user without a second factor (this worker's session of the user, else through the start page's form) and waits for the dataset list; admins sign in with signInAdmin. */
export async function signIn(page: Page, username: string): Promise<void> {
  const listed = page.getByRole('link', { name: 'E2E CT phantom', exact: true });
  if (await resumeSession(page, username)) return expect(listed).toBeVisible();
  await page.goto('/');
  await page.getByLabel('Username').fill(username);
  await page.getByLabel('Password', { exact: true }).fill(PASSWORD);
  await page.getByRole('button', { name: 'Sign in' }).click();
  await expect(listed).toBeVisible();
  await keepSession(page, username);
}

/** A fresh browser context (its own cookies) signed in as a user, on the dataset list. */
export async function signedInContext(browser: Browser, username: string): Promise<{ context: BrowserContext; page: Page }> {
  const context = await browser.newContext();
  const page = await context.newPage();
  await signIn(page, username);
  return { context, page };
}

/** The seeded phantom's dataset id, from the list's link. */
export async function phantomId(page: Page): Promise<string> {
  const href = await page.getByRole('link', { name: 'E2E CT phantom', exact: true }).getAttribute('href');
  return new URL(href!, 'http://x').searchParams.get('id')!;
}

/**
 * How long a viewer may take to be ready: fetch, check and decode the pages, upload them, compile
 * the shaders and draw on SwiftShader. Seconds on a quiet machine; sized for a busy 2-core one.
 */
export const VIEWER_READY_MS = 90_000;
/**
 * How long the feedback sheet may take to be ready (its entries, summary and charts fetched and
 * drawn): seconds normally, longer as the first page a cold server serves on a busy machine.
 */
export const SHEET_READY_MS = 90_000;
/**
 * How long a change may take to reach another open page through its feed (a poll every 2 s, then
 * a render): a few seconds normally. Without the live feed it would never arrive, so the generous
 * bound proves the same thing without racing the clock.
 */
export const LIVE_UPDATE_MS = 20_000;

/** Opens the viewer (with an optional fragment) and waits until it has rendered. */
export async function openViewer(page: Page, id: string, fragment = ''): Promise<void> {
  await page.goto(`/viewer/?id=${encodeURIComponent(id)}${fragment}`);
  await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
}

/**
 * Runs in the page (Playwright's or Puppeteer's evaluate): the 3D view's pixels (RGBA), its part
 * of the workspace's canvas read through a 2D copy, with its width.
 */
export function viewCanvasInPage(): { width: number; pixels: number[] } {
  const canvas = document.getElementById('views-canvas') as HTMLCanvasElement;
  const view = document.getElementById('view')!.getBoundingClientRect();
  const area = canvas.getBoundingClientRect();
  const scale = canvas.width / area.width;
  const x = Math.round((view.left - area.left) * scale);
  const y = Math.round((view.top - area.top) * scale);
  const copy = document.createElement('canvas');
  copy.width = Math.round(view.width * scale);
  copy.height = Math.round(view.height * scale);
  const context = copy.getContext('2d')!;
  context.drawImage(canvas, x, y, copy.width, copy.height, 0, 0, copy.width, copy.height);
  return { width: copy.width, pixels: Array.from(context.getImageData(0, 0, copy.width, copy.height).data) };
}

/** The rendered canvas's pixels (RGBA). */
export async function canvasPixels(page: Page): Promise<number[]> {
  return (await page.evaluate(viewCanvasInPage)).pixels;
}

/** The share of pixels brighter than `threshold` (sum of R, G and B). */
export function litShare(pixels: number[], threshold = 30): number {
  let n = 0;
  for (let i = 0; i < pixels.length; i += 4) if (pixels[i]! + pixels[i + 1]! + pixels[i + 2]! > threshold) n++;
  return n / (pixels.length / 4);
}

/** Largest per-channel difference between two images of the same size. */
export function maxDifference(a: number[], b: number[]): number {
  expect(a.length).toBe(b.length);
  let worst = 0;
  for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i]! - b[i]!));
  return worst;
}

/** The current TOTP code of a base32 secret (the seeded admin's by default). */
/** The code of this 30-second step, or of a later one (`ahead` steps on: the Worker allows one step of drift). */
export function totpCode(secret = process.env['E2E_TOTP']!, ahead = 0): string {
  return new TOTP({ secret: Secret.fromBase32(secret) }).generate({ timestamp: Date.now() + ahead * 30_000 });
}

/** Waits for the next 30-second TOTP step: a code works once, so a second check in the same step needs the next one. */
export async function nextTotpStep(page: Page): Promise<void> {
  await page.waitForTimeout(30_000 - (Date.now() % 30_000) + 500);
}

/**
 * Signs in the seeded admin: this worker's session of it where the server still takes it, else
 * with a TOTP code. When this step's code was spent already (another sign-in within the same
 * 30 s), it tries the next step's (the Worker allows one step of drift), and only when that was
 * spent too waits for the next step.
 */
export async function signInAdmin(page: Page, username = 'e2e-admin', secret = process.env['E2E_TOTP']!): Promise<void> {
  if (await resumeSession(page, username)) return;
  const inside = page.getByRole('heading', { name: 'Your datasets' });
  for (let attempt = 0; attempt < 4; attempt++) {
    await page.goto('/');
    await page.getByLabel('Username').fill(username);
    await page.getByLabel('Password', { exact: true }).fill(PASSWORD);
    await page.getByLabel('Authenticator code (admins)').fill(totpCode(secret, attempt % 2));
    await page.getByRole('button', { name: 'Sign in' }).click();
    const spent = page.getByText('That code is not valid; try the current one.');
    await expect(inside.or(spent)).toBeVisible();
    if (await inside.isVisible()) return keepSession(page, username);
    if (attempt % 2) await nextTotpStep(page);
  }
  throw new Error(`could not sign ${username} in with a fresh TOTP code`);
}

/** A fresh context with the seeded admin on the admin page, ready. */
export async function adminPage(browser: Browser): Promise<{ context: BrowserContext; page: Page }> {
  const context = await browser.newContext({ acceptDownloads: true });
  const page = await context.newPage();
  await signInAdmin(page);
  await page.goto('/admin/');
  await expect(page.locator('body[data-admin-ready="true"]')).toBeAttached();
  return { context, page };
}

/**
 * The server "down" for an upload's thumbnail until `restore()` (a 503 each try), so an upload stops
 * short of its dataset. The route stays and lets requests through afterwards: removing interception
 * while the page's converter workers come and go can hang Chromium's DevTools protocol.
 */
export async function thumbnailOutage(page: Page): Promise<{ restore(): void }> {
  let down = true;
  await page.route('**/objects/thumbnail.png', (route) =>
    down
      ? route.fulfill({ status: 503, contentType: 'application/json', body: '{"error":{"code":"down","message":"Service unavailable."}}' })
      : route.continue(),
  );
  return {
    restore() {
      down = false;
    },
  };
}
