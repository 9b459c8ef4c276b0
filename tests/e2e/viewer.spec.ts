import { expect, test } from '@playwright/test';
import { canvasPixels, litShare, VIEWER_READY_MS } from './session';

const password = process.env['E2E_PASSWORD']!;

test.describe('signing in and opening a study', () => {
  test('a wrong password is refused at the form', async ({ page }) => {
    await page.goto('/');
    await page.getByLabel('Username').fill('e2e-clinician');
    await page.getByLabel('Password', { exact: true }).fill('not the right password');
    await page.getByRole('button', { name: 'Sign in' }).click();
    await expect(page.getByRole('alert')).toHaveText('Wrong username or password.');
  });

  test('a clinician signs in, sees the granted dataset and the viewer renders it', async ({ page }) => {
    const cspViolations: string[] = [];
    page.on('console', (m) => {
      if (/Content Security Policy/i.test(m.text())) cspViolations.push(m.text());
    });
    await page.goto('/');
    await page.getByLabel('Username').fill('e2e-clinician');
    await page.getByLabel('Password', { exact: true }).fill(password);
    await page.getByRole('button', { name: 'Sign in' }).click();
    const link = page.getByRole('link', { name: 'E2E CT phantom', exact: true });
    await expect(link).toBeVisible();
    await expect(page.getByText(/CT · 48 × 48 × 36 voxels/)).toBeVisible();
    // The list shows each study's anterior MIP thumbnail, fetched through its signed URL.
    const thumbnail = page.getByRole('img', { name: 'Anterior maximum-intensity projection of E2E CT phantom' });
    await expect(thumbnail).toBeVisible();
    await expect.poll(() => thumbnail.evaluate((img: HTMLImageElement) => img.complete && img.naturalWidth)).toBeGreaterThan(0);
    await link.click();
    await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    await expect(page.getByRole('heading', { level: 1 })).toHaveText('E2E CT phantom');
    await expect(page.getByRole('status').filter({ hasText: 'Ready.' })).toBeVisible();
    expect(litShare(await canvasPixels(page))).toBeGreaterThan(0.01);
    // Editing the transfer function changes the rendering at once: drag every opacity to the top.
    const editor = page.getByRole('slider', { name: /Transfer function points/ });
    await expect(editor).toHaveAttribute('aria-valuetext', /point \d+ of \d+: value .* HU, opacity \d+ %/);
    const before = await page.evaluate(() => (document.getElementById('views-canvas') as HTMLCanvasElement).toDataURL());
    await editor.focus();
    for (let i = 0; i < 6; i++) {
      await page.keyboard.press(']');
      for (let k = 0; k < 6; k++) await page.keyboard.press('Shift+ArrowUp');
    }
    await expect.poll(() => page.evaluate(() => (document.getElementById('views-canvas') as HTMLCanvasElement).toDataURL())).not.toBe(before);
    const image = () => page.evaluate(() => (document.getElementById('views-canvas') as HTMLCanvasElement).toDataURL());
    // Lighting off, a clip box and a finer step each change what is drawn.
    for (const change of [
      () => page.getByLabel('Lighting', { exact: true }).uncheck(),
      () => page.getByLabel('Right from').fill('50'),
      () => page.getByLabel('Samples per voxel').fill('2'),
    ]) {
      const previous = await image();
      await change();
      await expect.poll(image).not.toBe(previous);
    }
    const download = page.waitForEvent('download');
    await page.getByRole('button', { name: 'Save image (PNG)' }).click();
    expect((await download).suggestedFilename()).toBe('E2E-CT-phantom.png');
    await page.getByRole('button', { name: 'Superior' }).click();
    await page.getByLabel('Mode').selectOption('mip');
    expect(cspViolations).toEqual([]);
  });

  test('the viewer says so when nobody is signed in', async ({ page }) => {
    await page.goto('/viewer/?id=00000000-0000-4000-8000-000000000000');
    await expect(page.locator('body[data-viewer-ready="error"]')).toBeAttached();
    await expect(page.getByRole('status').filter({ hasText: 'Sign in first' })).toBeVisible();
  });
});
