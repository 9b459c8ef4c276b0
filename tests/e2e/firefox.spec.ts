// The Firefox smoke test: Debian's Firefox ESR driven by puppeteer-core over WebDriver BiDi (the
// Playwright runner only schedules it; Playwright's own Firefox build is not Debian's).
import { expect, test } from '@playwright/test';
import { createHash } from 'node:crypto';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import puppeteer, { type Browser, type ElementHandle, type Page } from 'puppeteer-core';
import { convert } from '../../scripts/make-montage/convert';
import { FIREFOX, startXvfb } from '../../scripts/lib/firefox';
import { CLINICIAN, PASSWORD, viewCanvasInPage } from './session';

/** Mean brightness of the view canvas and its centre pixel. */
async function readCanvas(page: Page): Promise<{ mean: number; pixel: number[]; width: number }> {
  const { width, pixels } = await page.evaluate(viewCanvasInPage);
  let sum = 0;
  for (let i = 0; i < pixels.length; i += 4) sum += pixels[i]! + pixels[i + 1]! + pixels[i + 2]!;
  const height = pixels.length / 4 / width;
  const centre = (Math.floor(height / 2) * width + Math.floor(width / 2)) * 4;
  return { mean: sum / (pixels.length / 4), pixel: pixels.slice(centre, centre + 4), width };
}

/** Runs `body` on a page of Debian's Firefox ESR, on a virtual display, closed afterwards. */
async function withFirefox(body: (page: Page) => Promise<void>): Promise<void> {
  const xvfb = await startXvfb();
  let browser: Browser | undefined;
  try {
    browser = await puppeteer.launch({
      browser: 'firefox',
      executablePath: FIREFOX,
      headless: true,
      env: { ...process.env, DISPLAY: xvfb.display, MOZ_WEBRENDER: '0' },
      extraPrefsFirefox: { 'webgl.force-enabled': true, 'network.proxy.type': 0, 'browser.shell.checkDefaultBrowser': false },
    });
    await body(await browser.newPage());
  } finally {
    await browser?.close();
    xvfb.stop();
  }
}

test.describe('Firefox ESR', () => {
  test('opens a dataset, renders, changes a preset and reads a pixel', async ({ baseURL }) => {
    test.setTimeout(120_000);
    await withFirefox(async (page) => {
      await page.setViewport({ width: 800, height: 600 });
      await page.goto(`${baseURL}/`);
      await page.locator('input[name=username]').fill(CLINICIAN.username);
      await page.locator('input[name=password]').fill(PASSWORD);
      await page.locator('#sign-in-form button[type=submit]').click();
      await page.waitForSelector('#dataset-list a[href^="/viewer/"]');
      const webgl2 = await page.evaluate(() => document.createElement('canvas').getContext('webgl2') !== null);
      expect(webgl2, 'Firefox gives WebGL2 on this machine').toBe(true);
      await Promise.all([page.waitForNavigation(), page.locator('#dataset-list a[href^="/viewer/"]').click()]);
      await page.waitForSelector('body[data-viewer-ready]', { timeout: 60_000 });
      expect(await page.evaluate(() => document.body.dataset['viewerReady'])).toBe('true');
      await new Promise((r) => setTimeout(r, 500));
      const bone = await readCanvas(page);
      expect(bone.width).toBeGreaterThan(100);
      expect(bone.mean).toBeGreaterThan(3);
      await page.select('#preset', 'std:CT-Soft-Tissue');
      await page.waitForFunction(() => !(document.getElementById('lighting') as HTMLInputElement).checked);
      await new Promise((r) => setTimeout(r, 800));
      const soft = await readCanvas(page);
      expect(soft.pixel).toHaveLength(4);
      // Inside the volume's picture (premultiplied, so nearly opaque where rays saturate).
      expect(soft.pixel[3]).toBeGreaterThan(200);
      expect(Math.abs(soft.mean - bone.mean)).toBeGreaterThan(1);
    });
  });

  test('opens a local NIfTI: converted in its workers to exactly the CLI montage, and rendered', async ({ baseURL }) => {
    test.setTimeout(180_000);
    const work = mkdtempSync(join(tmpdir(), 'tessera-e2e-firefox-'));
    try {
      const sample = join(import.meta.dirname, '../../samples/ch2.nii.gz');
      await convert(sample, join(work, 'cli'));
      const expected = createHash('sha256')
        .update(readFileSync(join(work, 'cli', 'manifest.json')))
        .digest('hex');
      await withFirefox(async (page) => {
        await page.setViewport({ width: 800, height: 600 });
        await page.goto(`${baseURL}/viewer/?local`);
        const input = await page.waitForSelector('#local-files');
        // Only once the page listens for a chosen file (it says so: data-local-open="waiting"), or the choice goes unheard.
        await page.waitForSelector('body[data-local-open="waiting"]', { timeout: 60_000 });
        await (input as ElementHandle<HTMLInputElement>).uploadFile(sample);
        await page.waitForSelector('body[data-viewer-ready]', { timeout: 150_000 });
        expect(await page.evaluate(() => [document.body.dataset['viewerReady'], document.getElementById('status')!.textContent])).toEqual([
          'true',
          'Ready.',
        ]);
        expect(await page.evaluate(() => document.body.dataset['localManifestSha256'])).toBe(expected);
        expect((await readCanvas(page)).mean).toBeGreaterThan(3);
      });
    } finally {
      rmSync(work, { recursive: true, force: true });
    }
  });
});
