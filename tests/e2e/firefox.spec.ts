// The Firefox smoke test: Debian's Firefox ESR driven by puppeteer-core over WebDriver BiDi (the
// Playwright runner only schedules it; Playwright's own Firefox build is not Debian's).
import { expect, test } from '@playwright/test';
import puppeteer, { type Browser, type Page } from 'puppeteer-core';
import { FIREFOX, startXvfb } from '../../scripts/lib/firefox';
import { CLINICIAN, PASSWORD } from './session';

/** Mean brightness of the view canvas, read through a 2D copy, and one pixel. */
function readCanvas(page: Page): Promise<{ mean: number; pixel: number[]; width: number }> {
  return page.evaluate(() => {
    const canvas = document.getElementById('view') as HTMLCanvasElement;
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const context = copy.getContext('2d')!;
    context.drawImage(canvas, 0, 0);
    const data = context.getImageData(0, 0, copy.width, copy.height).data;
    let sum = 0;
    for (let i = 0; i < data.length; i += 4) sum += data[i]! + data[i + 1]! + data[i + 2]!;
    const centre = (Math.floor(copy.height / 2) * copy.width + Math.floor(copy.width / 2)) * 4;
    return { mean: sum / (data.length / 4), pixel: Array.from(data.slice(centre, centre + 4)), width: copy.width };
  });
}

test.describe('Firefox ESR', () => {
  test('opens a dataset, renders, changes a preset and reads a pixel', async ({ baseURL }) => {
    test.setTimeout(120_000);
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
      const page = await browser.newPage();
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
      expect(soft.pixel[3]).toBe(255);
      expect(Math.abs(soft.mean - bone.mean)).toBeGreaterThan(1);
    } finally {
      await browser?.close();
      xvfb.stop();
    }
  });
});
