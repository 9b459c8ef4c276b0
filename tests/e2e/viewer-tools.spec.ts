import { readFile } from 'node:fs/promises';
import { expect, test, type Page } from '@playwright/test';
import { canvasPixels, CLINICIAN, litShare, maxDifference, openViewer, phantomId, signIn, VIEWER_READY_MS } from './session';

/** Mean of R+G+B over the canvas, the mean of each channel, and the share of pixels not black. */
async function brightness(page: Page): Promise<{ total: number; r: number; g: number; b: number; covered: number }> {
  const px = await canvasPixels(page);
  let r = 0;
  let g = 0;
  let b = 0;
  let covered = 0;
  for (let i = 0; i < px.length; i += 4) {
    r += px[i]!;
    g += px[i + 1]!;
    b += px[i + 2]!;
    if (px[i]! + px[i + 1]! + px[i + 2]! > 15) covered++;
  }
  const n = px.length / 4;
  return { total: (r + g + b) / n, r: r / n, g: g / n, b: b / n, covered: covered / n };
}

const settle = (page: Page) => page.waitForTimeout(500);
let id: string;

test.describe('viewer tools', () => {
  test.beforeEach(async ({ page }) => {
    await signIn(page, CLINICIAN.username);
    id = await phantomId(page);
  });

  test("the editor works from the keyboard alone: raising one point's opacity shows more, lowering them darkens the rendering", async ({
    page,
  }) => {
    await openViewer(page, id);
    const editor = page.getByRole('slider', { name: /Transfer function points/ });
    // Reach the editor with Tab only.
    for (let i = 0; i < 80 && !(await editor.evaluate((e) => e === document.activeElement)); i++) await page.keyboard.press('Tab');
    await expect(editor).toBeFocused();
    await settle(page);
    const start = await brightness(page);
    // CT-Bone on the phantom: point 2 starts the soft-tissue ramp (transparent), point 3 is bone.
    await page.keyboard.press(']');
    await expect(editor).toHaveAttribute('aria-valuetext', /point 2 of 4: .* opacity 0 %/);
    for (let k = 0; k < 4; k++) await page.keyboard.press('Shift+ArrowUp');
    await expect(editor).toHaveAttribute('aria-valuetext', /point 2 of 4: .* opacity 40 %/);
    await settle(page);
    const raised = await brightness(page);
    // Soft tissue now shows around the bone: more of the screen is covered.
    expect(raised.covered).toBeGreaterThan(start.covered * 1.1);
    for (let k = 0; k < 4; k++) await page.keyboard.press('Shift+ArrowDown');
    for (const point of [3, 4]) {
      await page.keyboard.press(']');
      for (let k = 0; k < 10; k++) await page.keyboard.press('Shift+ArrowDown');
      await expect(editor).toHaveAttribute('aria-valuetext', new RegExp(`point ${point} of 4: .* opacity 0 %`));
    }
    await settle(page);
    // Bone made transparent: the rendering darkens below where it started.
    const lowered = await brightness(page);
    expect(lowered.total).toBeLessThan(start.total * 0.8);
    // Delete removes the selected point: the count in its description drops.
    const count = (text: string | null) => Number(/of (\d+)/.exec(text ?? '')![1]);
    const points = count(await editor.getAttribute('aria-valuetext'));
    await page.keyboard.press('Delete');
    await expect.poll(async () => count(await editor.getAttribute('aria-valuetext'))).toBe(points - 1);
    await expect(page.getByLabel('Preset', { exact: true })).toHaveValue('');
  });

  test('switching a preset changes the rendering and its lighting', async ({ page }) => {
    await openViewer(page, id);
    await expect(page.getByLabel('Preset', { exact: true })).toHaveValue('std:CT-Bone');
    await settle(page);
    const bone = await canvasPixels(page);
    await page.getByLabel('Preset', { exact: true }).selectOption({ label: 'CT-Soft-Tissue' });
    await expect(page.getByLabel('Lighting', { exact: true })).not.toBeChecked();
    await settle(page);
    expect(maxDifference(await canvasPixels(page), bone)).toBeGreaterThan(50);
    await page.getByLabel('Preset', { exact: true }).selectOption({ label: 'MIP, grey ramp over the volume' });
    await expect(page.getByLabel('Mode')).toHaveValue('mip');
    await settle(page);
    const mip = await brightness(page);
    // A grey ramp: the channels are equal.
    expect(Math.abs(mip.r - mip.b)).toBeLessThan(0.5);
    expect(mip.total).toBeGreaterThan(10);
  });

  test('a copied link opens the same view in another tab: same state, same pixels', async ({ page, context }) => {
    await context.grantPermissions(['clipboard-read', 'clipboard-write']);
    await openViewer(page, id);
    await page.getByLabel('Preset', { exact: true }).selectOption({ label: 'CT-AAA' });
    await page.locator('#view').focus();
    for (const key of ['ArrowRight', 'ArrowRight', 'ArrowDown', '-']) await page.keyboard.press(key);
    await page.getByLabel('Projection').selectOption('orthographic');
    await page.getByLabel('Right from').fill('20');
    await page.getByLabel('Mode').selectOption('composite');
    await settle(page);
    await page.getByRole('button', { name: 'Copy link to this view' }).click();
    await expect(page.getByRole('status').filter({ hasText: 'Link to this view copied.' })).toBeVisible();
    const link = await page.evaluate(() => navigator.clipboard.readText());
    expect(link).toMatch(new RegExp(`/viewer/\\?id=${id}#v=2&`));
    await settle(page);
    const seen = await canvasPixels(page);
    const other = await context.newPage();
    await other.goto(link);
    await expect(other.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    await settle(other);
    expect(new URL(other.url()).hash).toBe(new URL(link).hash);
    await expect(other.getByLabel('Projection')).toHaveValue('orthographic');
    await expect(other.getByLabel('Right from')).toHaveValue('20');
    expect(maxDifference(await canvasPixels(other), seen)).toBeLessThanOrEqual(2);
  });

  test('a damaged link says so and shows the default view', async ({ page }) => {
    await openViewer(page, id, '#v=1&c=1,0,0,0,1,0,0,p&t=oops');
    await expect(page.getByRole('status').filter({ hasText: "This link's view could not be read" })).toBeVisible();
    await expect(page.getByLabel('Preset', { exact: true })).toHaveValue('std:CT-Bone');
  });

  test('colour maps recolour, and right-drag sets window/level', async ({ page }) => {
    await openViewer(page, id);
    await settle(page);
    const plain = await brightness(page);
    expect(plain.g).toBeGreaterThan(plain.r * 0.6);
    // Cool-warm puts the top of the span (bone) at its deep red.
    await page.getByLabel('Colour map').selectOption('Cool-warm');
    await settle(page);
    const warm = await brightness(page);
    expect(warm.g).toBeLessThan(warm.r * 0.6);
    const tfPart = () => new URL(page.url()).hash.split('&').find((p) => p.startsWith('t='));
    const tfBefore = tfPart();
    const box = (await page.locator('#view').boundingBox())!;
    const before = await canvasPixels(page);
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down({ button: 'right' });
    await page.mouse.move(box.x + box.width / 2 + 60, box.y + box.height / 2 + 80, { steps: 6 });
    await page.mouse.up({ button: 'right' });
    await settle(page);
    expect(maxDifference(await canvasPixels(page), before)).toBeGreaterThan(20);
    // The transfer function itself moved (as the address records it).
    await expect.poll(tfPart).not.toBe(tfBefore);
  });

  test('own presets save, export, delete and import, and a bad file is refused with its reason', async ({ page }) => {
    await openViewer(page, id);
    await page.getByLabel('Colour map').selectOption('Cool-warm');
    await settle(page);
    await page.getByLabel('Preset name').fill('My hot bone');
    await page.getByRole('button', { name: 'Save as my preset' }).click();
    await expect(page.getByLabel('Preset', { exact: true })).toHaveValue('mine:My hot bone');
    const download = page.waitForEvent('download');
    await page.getByRole('button', { name: 'Export my presets (JSON)' }).click();
    const file = await (await download).path();
    const exported = JSON.parse(await readFile(file!, 'utf8'));
    expect(exported).toMatchObject({ format: 'tessera-presets', version: 1, presets: [{ name: 'My hot bone' }] });
    await page.getByRole('button', { name: 'Delete my preset' }).click();
    await expect(page.locator('#preset option[value="mine:My hot bone"]')).toHaveCount(0);
    await page.getByLabel('Import presets (JSON)').setInputFiles(file!);
    await expect(page.getByRole('status').filter({ hasText: 'Imported 1 preset.' })).toBeVisible();
    await page.getByLabel('Preset', { exact: true }).selectOption({ label: 'CT-Bone' });
    await settle(page);
    const bone = await canvasPixels(page);
    await page.getByLabel('Preset', { exact: true }).selectOption('mine:My hot bone');
    await settle(page);
    expect(maxDifference(await canvasPixels(page), bone)).toBeGreaterThan(20);
    await page.getByLabel('Import presets (JSON)').setInputFiles({
      name: 'bad.json',
      mimeType: 'application/json',
      buffer: Buffer.from('{"format":"tessera-presets","version":1,"presets":[{"name":"x","tf":[],"lighting":{}}]}'),
    });
    await expect(page.getByRole('status').filter({ hasText: /Nothing imported: preset 1 \(x\)/ })).toBeVisible();
  });

  test('on a HiDPI screen the canvas has device pixels, and it follows a resized window', async ({ browser }) => {
    const context = await browser.newContext({ deviceScaleFactor: 2, viewport: { width: 700, height: 600 } });
    const page = await context.newPage();
    await signIn(page, CLINICIAN.username);
    await openViewer(page, id);
    // One canvas behind every view of the workspace, sized to the views' area in device pixels.
    const size = () =>
      page
        .locator('#views-canvas')
        .evaluate((c: HTMLCanvasElement) => ({ width: c.width, height: c.height, css: c.clientWidth, cssHeight: c.clientHeight }));
    const first = await size();
    expect(first.width).toBe(first.css * 2);
    expect(first.height).toBe(first.cssHeight * 2);
    await page.setViewportSize({ width: 520, height: 600 });
    await expect.poll(async () => (await size()).width).toBe((await size()).css * 2);
    expect((await size()).width).toBeLessThan(first.width);
    await settle(page);
    expect(litShare(await canvasPixels(page))).toBeGreaterThan(0.01);
    await context.close();
  });

  test('a browser without WebGL2 is told so plainly, and can still reach the feedback sheet', async ({ page }) => {
    await page.addInitScript(() => {
      const original = HTMLCanvasElement.prototype.getContext;
      HTMLCanvasElement.prototype.getContext = function (this: HTMLCanvasElement, kind: string, ...rest: unknown[]) {
        return kind === 'webgl2' ? null : (original as (...a: unknown[]) => RenderingContext | null).call(this, kind, ...rest);
      } as typeof original;
    });
    await page.goto(`/viewer/?id=${id}`);
    await expect(page.locator('body[data-viewer-ready="error"]')).toBeAttached();
    await expect(
      page.getByRole('status').filter({ hasText: 'This browser cannot show 3D here: WebGL2 is missing or turned off.' }),
    ).toBeVisible();
    await expect(page.getByRole('link', { name: /All feedback for this study/ })).toHaveAttribute('href', `/feedback/?id=${id}`);
  });

  test('an expired page URL is signed again without the user noticing', async ({ page }) => {
    let refused = 0;
    await page.route('**/montages/**', async (route) => {
      if (refused++ === 0)
        return route.fulfill({ status: 403, contentType: 'application/json', body: '{"error":{"code":"forbidden","message":"expired"}}' });
      return route.continue();
    });
    let lookups = 0;
    page.on('request', (r) => {
      if (new URL(r.url()).pathname === `/api/datasets/${id}`) lookups++;
    });
    await openViewer(page, id);
    await expect(page.getByRole('status').filter({ hasText: 'Ready.' })).toBeVisible();
    expect(refused).toBeGreaterThanOrEqual(2);
    expect(lookups).toBe(2);
  });
});
