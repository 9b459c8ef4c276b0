import { expect, test } from '@playwright/test';
import { canvasPixels, litShare, signIn, viewCanvasInPage, VIEWER_READY_MS } from './session';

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
    await expect(
      page
        .getByRole('listitem')
        .filter({ has: link })
        .getByText(/CT · 48 × 48 × 36 voxels/),
    ).toBeVisible();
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
    await expect
      .poll(() => page.evaluate(() => (document.getElementById('views-canvas') as HTMLCanvasElement).toDataURL()))
      .not.toBe(before);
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

test.describe('progressive loading', () => {
  test('a study with a coarse level is shown and usable on it first, then at full resolution in the same framing', async ({ page }) => {
    test.setTimeout(VIEWER_READY_MS * 2);
    await signIn(page, 'e2e-clinician');
    const link = page.getByRole('link', { name: 'E2E layered phantom', exact: true });
    await expect(link).toBeVisible();
    // The full-resolution pages wait until the coarse picture has been looked at.
    let release: () => void = () => undefined;
    const held = new Promise<void>((resolve) => (release = resolve));
    const asked: string[] = [];
    await page.route(/\/montages\/[^/]+\/(page|coarse)-\d+\.png/, async (route) => {
      const file = new URL(route.request().url()).pathname.split('/').pop()!;
      asked.push(file);
      if (file.startsWith('page-')) await held;
      await route.continue();
    });
    await link.click();
    await expect(page.locator('body[data-volume-level="coarse"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    // Coarse pages were asked for before any full one.
    expect(asked.findIndex((f) => f.startsWith('page-'))).toBeGreaterThan(asked.findIndex((f) => f.startsWith('coarse-')));
    await expect(page.locator('#status')).toHaveText(/Coarse preview shown; loading the full resolution: \d+ %/, {
      timeout: VIEWER_READY_MS,
    });
    await expect(page.locator('#progress')).toHaveAttribute('aria-valuetext', /^(Coarse preview|Full resolution): \d+ %$/);
    await expect(page.locator('body')).toHaveAttribute('data-volume-dims', '32×32×24');
    // Where the 3D view's picture lies: the box of its lit pixels, and their share.
    const framing = async () => {
      const { width, pixels } = await page.evaluate(viewCanvasInPage);
      const box = { x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity };
      for (let i = 0; i < pixels.length / 4; i++) {
        if (pixels[4 * i]! + pixels[4 * i + 1]! + pixels[4 * i + 2]! <= 30) continue;
        const x = i % width;
        const y = Math.floor(i / width);
        box.x0 = Math.min(box.x0, x);
        box.x1 = Math.max(box.x1, x);
        box.y0 = Math.min(box.y0, y);
        box.y1 = Math.max(box.y1, y);
      }
      return { lit: litShare(pixels), box, side: Math.min(width, pixels.length / 4 / width) };
    };
    const before = await framing();
    expect(before.lit).toBeGreaterThan(0.01);
    release();
    await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    await expect(page.locator('body[data-volume-level="full"]')).toBeAttached();
    await expect(page.locator('#status')).toHaveText('Ready.');
    await expect(page.locator('#progress')).toBeHidden();
    await expect(page.locator('body')).toHaveAttribute('data-volume-dims', '64×64×48');
    const after = await framing();
    // The picture stays where it was and about as large: each edge within 3 % of the view (the
    // coarse voxels are twice as large, so its edges blur by about one of them), no jump in framing.
    for (const side of ['x0', 'y0', 'x1', 'y1'] as const)
      expect(Math.abs(after.box[side] - before.box[side]), side).toBeLessThanOrEqual(0.03 * before.side);
    expect(Math.abs(after.lit / before.lit - 1)).toBeLessThan(0.15);
  });
});

test('a study from a lossy-compressed source says so beside its figures and when it is ready', async ({ page }) => {
  test.setTimeout(VIEWER_READY_MS * 2);
  await signIn(page, 'e2e-clinician');
  const link = page.getByRole('link', { name: 'E2E CT phantom', exact: true });
  // The dataset's answer as the Worker gives it, its manifest marked as the converter marks a lossy source.
  await page.route(/\/api\/datasets\/[^/?]+$/, async (route) => {
    const response = await route.fetch();
    const body = await response.json();
    body.manifest.lossyCompression = 'JPEG baseline (process 1)';
    await route.fulfill({ response, json: body });
  });
  await link.click();
  await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
  await expect(page.locator('#status')).toHaveText(
    'Lossy-compressed source (JPEG baseline (process 1)): fine detail may differ from the original acquisition.',
  );
  await expect(page.locator('#meta')).toContainText('lossy-compressed source');
});
