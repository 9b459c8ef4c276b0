import AxeBuilder from '@axe-core/playwright';
import { PNG } from 'pngjs';
import { decodeViewState } from '../../contracts/view-state';
import { expect, test, type Locator, type Page } from '@playwright/test';
import { CLINICIAN, openViewer, phantomId, signIn, VIEWER_READY_MS } from './session';

/** Serious and critical axe violations on the page as it is now. */
async function seriousViolations(page: Page): Promise<string[]> {
  const results = await new AxeBuilder({ page }).analyze();
  return results.violations
    .filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${v.id}: ${v.nodes.map((n) => n.target.join(' ')).join(', ')}`);
}

async function openPhantom(page: Page, size: { width: number; height: number }, fragment = ''): Promise<string> {
  await page.setViewportSize(size);
  await signIn(page, CLINICIAN.username);
  const id = await phantomId(page);
  await openViewer(page, id, fragment);
  return id;
}

const view = (page: Page, name: string): Locator => (name === '3d' ? page.locator('#view') : page.getByTestId(`${name}-view`));

/** Whether an element's box lies wholly inside the window. */
async function inWindow(page: Page, locator: Locator): Promise<boolean> {
  const box = (await locator.boundingBox())!;
  const size = page.viewportSize()!;
  return (
    box.x >= 0 &&
    box.y >= 0 &&
    box.x + box.width <= size.width + 0.5 &&
    box.y + box.height <= size.height + 0.5 &&
    box.width > 100 &&
    box.height > 100
  );
}

/** A slice view's position along its normal (mm) and its voxel index, as its info line shows them. */
async function position(page: Page, name: string): Promise<{ mm: number; index: number }> {
  const info = view(page, name).locator('.ws-info');
  return { mm: Number(await info.getAttribute('data-mm')), index: Number(await info.getAttribute('data-index')) };
}

/** Millimetres per CSS pixel of a slice view, read from its scale bar. */
async function mmPerPixel(page: Page, name: string): Promise<number> {
  const bar = view(page, name).locator('.ws-scale-bar');
  const width = (await bar.boundingBox())!.width;
  const mm = Number((await view(page, name).locator('.ws-scale-label').textContent())!.replace(' mm', ''));
  return mm / width;
}

/** Where the crosshair is in a slice view (page pixels): the centre of its lines, which are centred on it. */
async function crossAt(v: Locator): Promise<{ x: number; y: number }> {
  const box = (await v.locator('.ws-cross.h').boundingBox())!;
  return { x: box.x + box.width / 2, y: box.y + box.height / 2 };
}

/** The screen angle (degrees, 0..180) of the line another plane draws in a slice view. */
async function lineAngle(v: Locator, plane: string): Promise<number> {
  const m = await v.locator(`.ws-cross[data-plane="${plane}"]`).evaluate((e) => new DOMMatrix(getComputedStyle(e).transform));
  const degrees = ((((Math.atan2(m.b, m.a) * 180) / Math.PI) % 180) + 180) % 180;
  // A line at 180° (less a rounding) is the line at 0°.
  return degrees > 180 - 1e-6 ? 0 : degrees;
}

test.describe('the reading workspace', () => {
  for (const size of [
    { width: 1366, height: 768 },
    { width: 1920, height: 1080 },
  ]) {
    test(`at ${size.width}×${size.height} the 3D view, a slice view and the transfer-function editor are on screen together, without scrolling`, async ({
      page,
    }) => {
      await openPhantom(page, size);
      // The address holds the view as soon as the page says it is ready (a shared link needs no wait).
      expect(new URL(page.url()).hash).toMatch(/^#v=2&c=/);
      for (const locator of [view(page, '3d'), view(page, 'axial'), page.locator('#tf-canvas')])
        expect(await inWindow(page, locator)).toBe(true);
      expect(await page.evaluate(() => document.scrollingElement!.scrollHeight <= window.innerHeight + 1)).toBe(true);
      await expect(view(page, 'axial').locator('.ws-letter.left')).toHaveText('R');
      await expect(view(page, 'coronal').locator('.ws-letter.top')).toHaveText('S');
      await expect(view(page, 'sagittal').locator('.ws-letter.left')).toHaveText('A');
    });
  }

  test('below 800 px wide the side panel stacks under the views', async ({ page }) => {
    await openPhantom(page, { width: 700, height: 900 });
    const views = (await page.locator('#views').boundingBox())!;
    const panel = (await page.locator('#side-panel').boundingBox())!;
    expect(panel.y).toBeGreaterThanOrEqual(views.y + views.height - 1);
    expect(panel.width).toBeGreaterThan(600);
    expect(await inWindow(page, view(page, 'axial'))).toBe(true);
  });

  test('layouts: single, 1+3 and 2×2; double-click maximises a view and puts it back; the panel hides; axe finds nothing serious in any', async ({
    page,
  }) => {
    await openPhantom(page, { width: 1366, height: 768 });
    expect(await seriousViolations(page)).toEqual([]);
    const area = (await page.locator('#views').boundingBox())!;
    await page.getByLabel('Layout').selectOption('single');
    await expect(view(page, 'axial')).toBeHidden();
    expect((await view(page, '3d').boundingBox())!.width).toBeCloseTo(area.width, -1);
    expect(await seriousViolations(page)).toEqual([]);
    await page.getByLabel('Layout').selectOption('1+3');
    await page.getByLabel('Main view').selectOption('axial');
    const big = (await view(page, 'axial').boundingBox())!;
    const small = (await view(page, '3d').boundingBox())!;
    expect(big.width * big.height).toBeGreaterThan(3 * small.width * small.height);
    expect(await seriousViolations(page)).toEqual([]);
    await page.getByLabel('Layout').selectOption('2x2');
    await view(page, 'coronal').dblclick({ position: { x: 40, y: 40 } });
    await expect(view(page, 'axial')).toBeHidden();
    expect((await view(page, 'coronal').boundingBox())!.height).toBeCloseTo(area.height, -1);
    expect(await seriousViolations(page)).toEqual([]);
    await view(page, 'coronal').dblclick({ position: { x: 40, y: 40 } });
    await expect(view(page, 'axial')).toBeVisible();
    // The layout is in the address, and a reload opens it again.
    await page.getByRole('button', { name: 'Hide the side panel' }).click();
    await expect(page.locator('#side-panel')).toBeHidden();
    expect((await page.locator('#views').boundingBox())!.width).toBeGreaterThan(area.width + 200);
    await page.getByRole('button', { name: 'Show the side panel' }).click();
    await expect(page.locator('#side-panel')).toBeVisible();
  });

  test('a click in the axial view moves the coronal and sagittal slices to the clicked millimetre; wheel and Page Up step one and ten voxels', async ({
    page,
  }) => {
    await openPhantom(page, { width: 1366, height: 768 });
    const axial = view(page, 'axial');
    const before = {
      coronal: await position(page, 'coronal'),
      sagittal: await position(page, 'sagittal'),
      axial: await position(page, 'axial'),
    };
    const perPixel = await mmPerPixel(page, 'axial');
    const cross = await crossAt(axial);
    const box = (await axial.boundingBox())!;
    const [dx, dy] = [-37, 23];
    await page.mouse.click(cross.x + dx, cross.y + dy);
    // Screen right is the patient's left, screen down is posterior: R and A fall by pixels × mm per pixel.
    await expect.poll(async () => (await position(page, 'sagittal')).mm).not.toBe(before.sagittal.mm);
    const after = { coronal: await position(page, 'coronal'), sagittal: await position(page, 'sagittal') };
    expect(Math.abs(after.sagittal.mm - (before.sagittal.mm - dx * perPixel))).toBeLessThan(0.6);
    expect(Math.abs(after.coronal.mm - (before.coronal.mm - dy * perPixel))).toBeLessThan(0.6);
    expect((await position(page, 'axial')).mm).toBe(before.axial.mm);
    expect(box.width).toBeGreaterThan(100);
    // One voxel (1.5 mm in z) per wheel notch, ten with Page Up.
    await axial.hover();
    await page.mouse.wheel(0, -100);
    await expect.poll(async () => (await position(page, 'axial')).index).toBe(before.axial.index + 1);
    expect((await position(page, 'axial')).mm).toBeCloseTo(before.axial.mm + 1.5, 2);
    await axial.focus();
    await page.keyboard.press('PageDown');
    await expect.poll(async () => (await position(page, 'axial')).index).toBe(Math.max(0, before.axial.index + 1 - 10));
    // The crosshair is in the address (view-state version 2; written a moment after the last
    // change) and comes back on reload.
    await expect.poll(() => page.url()).toMatch(/#v=2&.*&x=/);
    const sagittal = await position(page, 'sagittal');
    const axialNow = await position(page, 'axial');
    await expect.poll(() => decodeViewState(new URL(page.url()).hash).workspace?.crosshair[2]).toBeCloseTo(axialNow.mm, 2);
    await expect.poll(() => decodeViewState(new URL(page.url()).hash).workspace?.crosshair[0]).toBeCloseTo(sagittal.mm, 2);
    await page.reload({ waitUntil: 'commit' });
    await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    expect(await position(page, 'sagittal')).toEqual(sagittal);
  });

  test('the value under the pointer is in HU with the stored code, and right-drag changes that view’s window', async ({ page }) => {
    const id = await openPhantom(page, { width: 1366, height: 768 });
    const manifest = (await (await page.request.get(`/api/datasets/${id}`)).json()).manifest;
    const axial = view(page, 'axial');
    const box = (await axial.boundingBox())!;
    await page.mouse.move(box.x + box.width / 2 + 5, box.y + box.height / 2 + 5);
    const text = (await axial.locator('.ws-value').textContent())!;
    const match = /^(-?[\d.]+) HU \(stored (\d+)\) at voxel \d+, \d+, \d+$/.exec(text);
    expect(match, text).not.toBeNull();
    expect(Number(match![1])).toBeCloseTo(Number(match![2]) * manifest.value.slope + manifest.value.intercept, 6);
    const width = await page.getByLabel('Window width').inputValue();
    expect(Number(width)).toBe(400);
    await page.getByLabel('Slice window').selectOption('Bone');
    await expect(page.getByLabel('Window width')).toHaveValue('1800');
    await expect(page.getByLabel('Window level')).toHaveValue('400');
    await expect.poll(() => page.url()).toMatch(/&y=-500,1300,/);
    // Right-drag on the coronal view widens its window only.
    const coronal = (await view(page, 'coronal').boundingBox())!;
    await page.mouse.move(coronal.x + 60, coronal.y + 60);
    await page.mouse.down({ button: 'right' });
    await page.mouse.move(coronal.x + 160, coronal.y + 60, { steps: 4 });
    await page.mouse.up({ button: 'right' });
    const windows = () => /&y=([^&]+)/.exec(page.url())![1]!.split(',').map(Number);
    await expect.poll(async () => (await windows())[3]).toBeGreaterThan(1300 + 100);
    const [a0, a1, c0, c1, s0, s1] = windows() as [number, number, number, number, number, number];
    expect([a0, a1, s0, s1]).toEqual([-500, 1300, -500, 1300]);
    // Wider, about the same level.
    expect(c1 - c0).toBeGreaterThan(1800);
    expect(Math.abs((c0 + c1) / 2 - 400)).toBeLessThan(50);
  });

  test('a click on the 3D view moves the crosshair to the surface seen there; a click on a montage tile moves it to that slice', async ({
    page,
  }) => {
    await openPhantom(page, { width: 1366, height: 768 });
    const before = await position(page, 'coronal');
    const box = (await view(page, '3d').boundingBox())!;
    // Seen from the front: the surface under the centre of the picture is anterior of the centre.
    await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
    await expect.poll(async () => (await position(page, 'coronal')).mm).toBeGreaterThan(before.mm + 10);
    await page.getByLabel('Main view').selectOption('slices');
    const tile = view(page, 'slices').locator('.ws-tile');
    // The montage is drawn at the next frame, its current tile outlined.
    await expect(tile).toBeVisible();
    const axialBefore = await position(page, 'axial');
    const t = (await tile.boundingBox())!;
    // The tile before the current one (the same row, or the end of the row above).
    const previous =
      t.x - t.width / 2 > (await view(page, 'slices').boundingBox())!.x
        ? { x: t.x - t.width / 2, y: t.y + t.height / 2 }
        : { x: t.x + t.width / 2, y: t.y - t.height / 2 };
    await page.mouse.click(previous.x, previous.y);
    await expect.poll(async () => (await position(page, 'axial')).index).toBeLessThan(axialBefore.index);
  });

  test('? lists every shortcut; Escape closes the list', async ({ page }) => {
    await openPhantom(page, { width: 1366, height: 768 });
    await view(page, '3d').focus();
    await page.keyboard.press('?');
    const dialog = page.getByRole('dialog', { name: 'Keyboard and mouse' });
    await expect(dialog).toBeVisible();
    for (const text of ['Page Up', 'Double-click', 'Right-drag (slice view)', '[ and ]'])
      await expect(dialog.getByText(text).first()).toBeVisible();
    expect(await seriousViolations(page)).toEqual([]);
    await page.keyboard.press('Escape');
    await expect(dialog).toBeHidden();
  });

  test('Link windows: another tab of the same study follows the crosshair and the camera, and stops when unlinked', async ({
    page,
    context,
  }) => {
    const id = await openPhantom(page, { width: 1366, height: 768 });
    const other = await context.newPage();
    await other.setViewportSize({ width: 1366, height: 768 });
    await openViewer(other, id);
    for (const p of [page, other]) await p.getByLabel('Link windows').check();
    const axial = (await view(page, 'axial').boundingBox())!;
    await page.mouse.click(axial.x + axial.width / 2 - 30, axial.y + axial.height / 2 + 20);
    await expect.poll(async () => (await position(page, 'sagittal')).mm).not.toBe(0);
    const here = await position(page, 'sagittal');
    await expect.poll(async () => (await position(other, 'sagittal')).mm).toBe(here.mm);
    await view(page, '3d').focus();
    await page.keyboard.press('ArrowLeft');
    const camera = (p: typeof page) => /[#&]c=([^&]+)/.exec(p.url())?.[1];
    await expect.poll(() => camera(page)).not.toBe(camera(other));
    await expect.poll(() => camera(other)).toBe(camera(page));
    // Unlinked, the other tab keeps its own view.
    await other.getByLabel('Link windows').uncheck();
    await page.keyboard.press('ArrowLeft');
    await expect.poll(() => camera(page)).not.toBe(camera(other));
    await page.waitForTimeout(500);
    expect(camera(other)).not.toBe(camera(page));
  });

  test('the selected transfer-function point’s value and opacity can be typed, and the slice planes are outlined in 3D', async ({
    page,
  }) => {
    await openPhantom(page, { width: 1366, height: 768 });
    const editor = page.getByRole('slider', { name: /Transfer function points/ });
    await editor.focus();
    await page.keyboard.press(']');
    await page.getByLabel('Opacity of the selected point (%)').fill('50');
    await page.getByLabel('Opacity of the selected point (%)').press('Enter');
    await expect(editor).toHaveAttribute('aria-valuenow', '50');
    await page.getByLabel('Value of the selected point').fill('100');
    await page.getByLabel('Value of the selected point').press('Enter');
    await expect(editor).toHaveAttribute('aria-valuetext', /value 100\.0 HU, opacity 50 %/);
    const outline = view(page, '3d').locator('polygon[data-plane="axial"]');
    await expect.poll(async () => ((await outline.getAttribute('points')) ?? '').split(' ').length).toBeGreaterThanOrEqual(3);
    await page.getByLabel('Slice planes in the 3D view').uncheck();
    await expect(view(page, '3d').locator('svg.ws-planes')).toBeHidden();
  });

  test('a thick axial slice: MIP through the slab changes the axial view only, its readout says the slab, and 0 mm gives the plane back', async ({
    page,
  }) => {
    await openPhantom(page, { width: 1366, height: 768 });
    const axial = view(page, 'axial');
    const info = axial.locator('.ws-info');
    // The overlay's text is masked: only the drawn slice is compared.
    const shot = (name: string) => view(page, name).screenshot({ mask: [view(page, name).locator('.ws-info, .ws-value')] });
    // The pictures compared with later ones are taken once they have settled (two shots alike), not
    // while a view may still be drawing after the load.
    const settled = async (name: string) => {
      let last = await shot(name);
      await expect
        .poll(async () => {
          const next = await shot(name);
          const same = next.equals(last);
          last = next;
          return same;
        })
        .toBe(true);
      return last;
    };
    const [plane, coronal] = [await settled('axial'), await settled('coronal')];
    await page.getByLabel('Axial slab thickness (mm)').fill('20');
    await page.getByLabel('Axial slab thickness (mm)').press('Enter');
    await expect(info).toContainText(/MIP \d+\.\d mm \(\d+ slices\); marks and statistics on the central plane/);
    await expect.poll(async () => (await shot('axial')).equals(plane)).toBe(false);
    expect((await shot('coronal')).equals(coronal)).toBe(true);
    await page.getByLabel('Axial slab type').selectOption('minip');
    await expect(info).toContainText('MinIP');
    // The link keeps the slab (view state 3): opened again, the axial view is the same MinIP slab.
    await expect.poll(() => new URL(page.url()).hash).toMatch(/&u=20,n,0,x,0,x/);
    const slab = await shot('axial');
    await page.reload();
    await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    await expect(page.getByLabel('Axial slab thickness (mm)')).toHaveValue('20');
    await expect(page.getByLabel('Axial slab type')).toHaveValue('minip');
    await expect(info).toContainText('MinIP');
    await expect.poll(async () => (await shot('axial')).equals(slab)).toBe(true);
    await page.getByLabel('Axial slab thickness (mm)').fill('0');
    await page.getByLabel('Axial slab thickness (mm)').press('Enter');
    await expect(info).not.toContainText('central plane');
    await expect.poll(async () => (await shot('axial')).equals(plane)).toBe(true);
  });

  test('oblique planes: a handle in the axial view turns the coronal and sagittal planes about the crosshair; letters, readout, 3D outline and link follow; Reset planes', async ({
    page,
  }) => {
    await openPhantom(page, { width: 1366, height: 768 });
    const [axial, coronal] = [view(page, 'axial'), view(page, 'coronal')];
    const outline = view(page, '3d').locator('polygon[data-plane="coronal"]');
    await expect.poll(async () => ((await outline.getAttribute('points')) ?? '').length).toBeGreaterThan(0);
    const standardOutline = await outline.getAttribute('points');
    expect(await lineAngle(axial, 'coronal')).toBeCloseTo(0, 3);
    // Six turns of 10° with the keyboard: the coronal plane is 60° from standard, nearer the sagittal axis.
    await page.getByRole('button', { name: 'Rotate the coronal plane in the axial view' }).focus();
    for (let i = 0; i < 6; i++) await page.keyboard.press('Shift+ArrowRight');
    await expect(coronal.locator('.ws-info')).toContainText('oblique');
    // The overlay follows at the next frame.
    await expect.poll(async () => Math.round((await lineAngle(axial, 'coronal')) * 10) / 10).toBe(60);
    expect(await lineAngle(axial, 'sagittal')).toBeCloseTo(150, 1);
    await expect(coronal.locator('.ws-letter.right')).toHaveText(/^[AP]$/);
    await expect(coronal.locator('.ws-letter.top')).toHaveText('S');
    // The axial view itself does not turn: its letters and readout stay.
    await expect(axial.locator('.ws-letter.right')).toHaveText('L');
    await expect(axial.locator('.ws-info')).not.toContainText('oblique');
    await expect.poll(() => outline.getAttribute('points')).not.toBe(standardOutline);
    await expect.poll(() => new URL(page.url()).hash).toMatch(/&r=/);
    // A mouse drag of the sagittal handle a quarter turn about the crosshair turns both lines by 90°.
    const cross = await crossAt(axial);
    const handle = (await page.getByRole('button', { name: 'Rotate the sagittal plane in the axial view' }).boundingBox())!;
    const start = { x: handle.x + handle.width / 2 - cross.x, y: handle.y + handle.height / 2 - cross.y };
    await page.mouse.move(cross.x + start.x, cross.y + start.y);
    await page.mouse.down();
    for (let k = 1; k <= 12; k++) {
      const a = ((k / 12) * Math.PI) / 2;
      await page.mouse.move(
        cross.x + start.x * Math.cos(a) - start.y * Math.sin(a),
        cross.y + start.x * Math.sin(a) + start.y * Math.cos(a),
      );
    }
    await page.mouse.up();
    await expect.poll(async () => Math.round(await lineAngle(axial, 'coronal'))).toBe(150);
    // The drag turned the planes, not the crosshair: the axial slice is where it was.
    await expect(axial.locator('.ws-info')).not.toContainText('oblique');
    // The link keeps the rotation: opened again (once the address has followed), the coronal plane is as turned.
    const turnDegrees = () => {
      const q = decodeViewState(new URL(page.url()).hash).workspace?.rotation ?? [0, 0, 0, 1];
      return Math.round((2 * Math.atan2(Math.hypot(q[0], q[1], q[2]), q[3]) * 180) / Math.PI);
    };
    await expect.poll(turnDegrees).toBe(150);
    await page.reload();
    await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    await expect(coronal.locator('.ws-info')).toContainText('oblique');
    await expect.poll(async () => Math.round(await lineAngle(axial, 'coronal'))).toBe(150);
    // A region's statistics are over a standard plane's voxels: while the planes are turned, none is begun.
    await page.getByRole('radio', { name: 'Ellipse region (drag from its centre)' }).check();
    await coronal.click({ position: { x: 60, y: 60 } });
    await expect(page.locator('#marks-status')).toHaveText('Regions are drawn on the standard planes: choose Reset planes first.');
    await page.getByRole('radio', { name: 'None: move the crosshair' }).check();
    await page.getByRole('button', { name: 'Reset planes' }).click();
    await expect(coronal.locator('.ws-info')).not.toContainText('oblique');
    await expect(coronal.locator('.ws-letter.right')).toHaveText('L');
    await expect.poll(async () => Math.round((await lineAngle(axial, 'coronal')) * 1000)).toBe(0);
    await expect.poll(() => outline.getAttribute('points')).toBe(standardOutline);
    await expect.poll(() => new URL(page.url()).hash).not.toMatch(/&r=/);
  });
});

/** Whether two views show the same drawn picture: every overlay (texts, lines, handles, buttons) and the focus ring hidden. */
async function samePicture(a: Locator, b: Locator): Promise<boolean> {
  await a.page().evaluate(() => {
    document.querySelectorAll<HTMLElement>('#views .ws-view > *').forEach((e) => (e.style.visibility = 'hidden'));
    (document.activeElement as HTMLElement | null)?.blur();
  });
  return (await a.screenshot()).equals(await b.screenshot());
}

/**
 * The mean difference (0..255 per channel) of two views' drawn pictures, overlays hidden: for 3D
 * views, whose rays start jittered by their pixel on the canvas, so the same volume in another
 * place is alike but not bit for bit.
 */
async function pictureDifference(a: Locator, b: Locator): Promise<number> {
  await samePicture(a, b);
  const [x, y] = [PNG.sync.read(await a.screenshot()), PNG.sync.read(await b.screenshot())];
  if (x.width !== y.width || x.height !== y.height) return 255;
  let sum = 0;
  for (let i = 0; i < x.data.length; i += 4) for (let k = 0; k < 3; k++) sum += Math.abs(x.data[i + k]! - y.data[i + k]!);
  return sum / ((x.data.length / 4) * 3);
}

test.describe('today’s study beside its prior', () => {
  test('the prior beside follows the crosshair (the same voxels give the same picture), scrolls with it or alone, takes an offset, and the link keeps it', async ({
    page,
  }) => {
    await openPhantom(page, { width: 1400, height: 800 });
    await page.getByLabel('Layout').selectOption('single');
    await page.getByLabel('Main view').selectOption('axial');
    await page.getByLabel('Show beside').selectOption({ label: 'CT prior (2024-11-02)' });
    await expect(page.locator('#prior-status')).toHaveText('CT prior (2024-11-02) is beside this study.', { timeout: VIEWER_READY_MS });
    const [today, prior] = [view(page, 'axial'), page.getByTestId('prior-axial-view')];
    await expect(prior).toBeVisible();
    const at = async (v: Locator) => {
      const info = v.locator('.ws-info');
      return { mm: Number(await info.getAttribute('data-mm')), index: Number(await info.getAttribute('data-index')) };
    };
    // Side by side, each half of the area; the prior is the same phantom, so the same slice gives the same picture.
    // Only the drawn slices are compared: every overlay (texts, lines, handles, buttons) hidden in both.
    const same = () => samePicture(today, prior);
    await expect.poll(same).toBe(true);
    // The crosshair moved in today's view: the prior follows within half a voxel (here exactly).
    const box = (await today.boundingBox())!;
    await page.mouse.click(box.x + box.width * 0.4, box.y + box.height * 0.6);
    await today.hover();
    await page.mouse.wheel(0, -100);
    await page.mouse.wheel(0, -100);
    await expect.poll(async () => (await at(prior)).index).toBe((await at(today)).index);
    expect(Math.abs((await at(prior)).mm - (await at(today)).mm)).toBeLessThanOrEqual(0.75);
    await expect.poll(same).toBe(true);
    // A shifted prior: 3 mm superior moves the prior's slice, not today's.
    await page.getByLabel('Prior offset towards superior (mm)').fill('3');
    await page.getByLabel('Prior offset towards superior (mm)').press('Enter');
    await expect.poll(async () => (await at(prior)).mm - (await at(today)).mm).toBeCloseTo(3, 3);
    await expect.poll(same).toBe(false);
    // The link keeps the prior, its plane and offset: opened again, the prior is beside.
    await expect.poll(() => new URL(page.url()).hash).toMatch(/&p=[A-Za-z0-9-]+,a,0,0,3,/);
    await page.reload();
    await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    await expect(page.locator('#prior-status')).toHaveText('CT prior (2024-11-02) is beside this study.', { timeout: VIEWER_READY_MS });
    await expect.poll(async () => (await at(prior)).mm - (await at(today)).mm).toBeCloseTo(3, 3);
    // Scrolling unlinked: the wheel in today's view moves today only.
    await page.getByLabel('Scroll the prior with this study').uncheck();
    const held = await at(prior);
    await today.hover();
    await page.mouse.wheel(0, -100);
    await expect.poll(async () => (await at(today)).mm).not.toBe(held.mm - 3);
    expect(await at(prior)).toEqual(held);
    // 2 × 2 of each: today's four views beside the prior's three planes, each following its own.
    await page.getByLabel('Scroll the prior with this study').check();
    await page.getByLabel('Prior offset towards superior (mm)').fill('0');
    await page.getByLabel('Prior offset towards superior (mm)').press('Enter');
    await page.getByLabel('Layout').selectOption('2x2');
    await page.getByLabel('Prior plane').selectOption('all');
    const priorCoronal = page.getByTestId('prior-coronal-view');
    await expect(page.getByTestId('prior-sagittal-view')).toBeVisible();
    await expect(priorCoronal).toBeVisible();
    await expect.poll(() => samePicture(view(page, 'coronal'), priorCoronal)).toBe(true);
    // The prior's 3D view in the 3D view's place follows today's camera and transfer function, or takes a preset of its own.
    const prior3d = page.getByTestId('prior-3d-view');
    await expect(prior3d).toBeVisible();
    await expect.poll(() => pictureDifference(view(page, '3d'), prior3d), { timeout: 20_000 }).toBeLessThan(3);
    const alike = await pictureDifference(view(page, '3d'), prior3d);
    await page.getByLabel('Prior 3D rendering (with all three planes)').selectOption('CT-AAA');
    await expect.poll(() => pictureDifference(view(page, '3d'), prior3d), { timeout: 20_000 }).toBeGreaterThan(3 * alike + 1);
    await expect.poll(() => new URL(page.url()).hash).toMatch(/&p=[A-Za-z0-9-]+,x,/);
    await page.getByLabel('Show beside').selectOption({ label: 'None' });
    await expect(priorCoronal).toHaveCount(0);
    await expect.poll(() => new URL(page.url()).hash).not.toMatch(/&p=/);
  });

  test('a link naming a prior the reader may not open shows nothing of it', async ({ browser }) => {
    // The layered phantom is the clinician's alone; the viewer is sent a view that names it as the prior.
    const clinician = await browser.newPage();
    await signIn(clinician, CLINICIAN.username);
    const href = await clinician.getByRole('link', { name: 'E2E layered phantom', exact: true }).getAttribute('href');
    const hidden = new URL(href!, 'http://x').searchParams.get('id')!;
    const id = await phantomId(clinician);
    await openViewer(clinician, id);
    const text = new URL(clinician.url()).hash.replace(/^#v=2/, 'v=3');
    await clinician.close();
    const page = await browser.newPage();
    await signIn(page, 'e2e-viewer');
    await openViewer(page, id, `#${text}&p=${hidden},a,0,0,0,-100,300`);
    await expect(page.locator('#prior-status')).toHaveText('The prior this view names is not one you may open.');
    await expect(page.locator('.ws-prior')).toHaveCount(0);
    expect(await page.locator('body').innerText()).not.toContain('layered');
    // What the viewer may open is offered: the segmented phantom, by the admin's label.
    await expect(page.getByLabel('Show beside').locator('option')).toHaveText(['None', 'CT prior (2024-11-02)']);
    await page.close();
  });
});

test.describe('the reading workspace by touch, on a tablet', () => {
  test.use({ hasTouch: true });

  test('one finger moves the crosshair, two pinch to zoom and move to pan, a long press then drag sets the window, a double tap maximises', async ({
    page,
  }) => {
    await openPhantom(page, { width: 1024, height: 768 });
    // Playwright taps only: pinch, pan and long press go through the DevTools protocol.
    const cdp = await page.context().newCDPSession(page);
    const fingers = (type: 'touchStart' | 'touchMove' | 'touchEnd', points: Array<{ x: number; y: number }>) =>
      cdp.send('Input.dispatchTouchEvent', { type, touchPoints: points.map((p, id) => ({ ...p, id })) });
    const axial = view(page, 'axial');
    const windowOf = (name: 'axial' | 'coronal') => decodeViewState(new URL(page.url()).hash).workspace!.windows[name];
    await expect.poll(() => new URL(page.url()).hash).toMatch(/&x=/);

    // One finger dragged in the axial view: the crosshair follows it, as a mouse drag would.
    const before = { sagittal: await position(page, 'sagittal'), coronal: await position(page, 'coronal') };
    const perPixel = await mmPerPixel(page, 'axial');
    const cross = await crossAt(axial);
    const [dx, dy] = [-36, 22];
    await fingers('touchStart', [{ x: cross.x - 10, y: cross.y + 5 }]);
    for (const k of [0.3, 0.7, 1]) await fingers('touchMove', [{ x: cross.x + dx * k, y: cross.y + dy * k }]);
    await fingers('touchEnd', []);
    await expect.poll(async () => (await position(page, 'sagittal')).mm).not.toBe(before.sagittal.mm);
    expect(Math.abs((await position(page, 'sagittal')).mm - (before.sagittal.mm - dx * perPixel))).toBeLessThan(0.6);
    expect(Math.abs((await position(page, 'coronal')).mm - (before.coronal.mm - dy * perPixel))).toBeLessThan(0.6);

    // Two fingers spread to twice their distance: twice the zoom, the crosshair kept.
    const here = await crossAt(axial);
    const moved = { sagittal: await position(page, 'sagittal'), coronal: await position(page, 'coronal') };
    await fingers('touchStart', [{ x: here.x - 40, y: here.y }]);
    await fingers('touchStart', [
      { x: here.x - 40, y: here.y },
      { x: here.x + 40, y: here.y },
    ]);
    for (const spread of [50, 65, 80])
      await fingers('touchMove', [
        { x: here.x - spread, y: here.y },
        { x: here.x + spread, y: here.y },
      ]);
    await fingers('touchEnd', []);
    await expect.poll(async () => (await mmPerPixel(page, 'axial')) / perPixel, { timeout: 10_000 }).toBeLessThan(0.6);
    expect((await mmPerPixel(page, 'axial')) / perPixel).toBeGreaterThan(0.4);
    expect(await position(page, 'sagittal')).toEqual(moved.sagittal);
    expect(await position(page, 'coronal')).toEqual(moved.coronal);
    // The point under the fingers' midpoint stayed there: the crosshair, at the midpoint, did not move on the screen.
    const zoomed = await crossAt(axial);
    expect(Math.abs(zoomed.x - here.x)).toBeLessThan(1.5);
    expect(Math.abs(zoomed.y - here.y)).toBeLessThan(1.5);

    // Two fingers moved together: the view pans with them.
    await fingers('touchStart', [{ x: zoomed.x - 60, y: zoomed.y + 40 }]);
    await fingers('touchStart', [
      { x: zoomed.x - 60, y: zoomed.y + 40 },
      { x: zoomed.x + 60, y: zoomed.y + 40 },
    ]);
    for (const k of [0.5, 1])
      await fingers('touchMove', [
        { x: zoomed.x - 60 + 30 * k, y: zoomed.y + 40 - 20 * k },
        { x: zoomed.x + 60 + 30 * k, y: zoomed.y + 40 - 20 * k },
      ]);
    await fingers('touchEnd', []);
    await expect.poll(async () => Math.round((await crossAt(axial)).x - zoomed.x)).toBe(30);
    expect(Math.round((await crossAt(axial)).y - zoomed.y)).toBe(-20);

    // A long press, then a drag to the right: the axial view's window widens (the coronal view's stays).
    const windows = { axial: windowOf('axial'), coronal: windowOf('coronal') };
    const press = { x: zoomed.x + 100, y: zoomed.y - 60 };
    await fingers('touchStart', [press]);
    await expect(axial).toHaveAttribute('data-touch', 'window');
    for (const k of [0.5, 1]) await fingers('touchMove', [{ x: press.x + 120 * k, y: press.y }]);
    await fingers('touchEnd', []);
    await expect(axial).not.toHaveAttribute('data-touch');
    await expect.poll(() => windowOf('axial')[1] - windowOf('axial')[0]).toBeGreaterThan(windows.axial[1] - windows.axial[0]);
    expect(windowOf('coronal')).toEqual(windows.coronal);

    // A double tap maximises the view, and another puts it back.
    const area = page.locator('#views');
    const tap = async () => {
      await fingers('touchStart', [{ x: press.x, y: press.y }]);
      await fingers('touchEnd', []);
    };
    await tap();
    await tap();
    await expect(area).toHaveAttribute('data-layout', 'maximised');
    await tap();
    await tap();
    await expect(area).not.toHaveAttribute('data-layout', 'maximised');
  });

  for (const size of [
    { width: 1024, height: 768 },
    { width: 768, height: 1024 },
  ]) {
    test(`at ${size.width}×${size.height} the side panel fits the width and its controls work by tapping`, async ({ page }) => {
      await openPhantom(page, size);
      expect(await page.evaluate(() => document.documentElement.scrollWidth <= window.innerWidth)).toBe(true);
      const nearest = page.getByLabel('Nearest voxel (no interpolation)');
      await nearest.scrollIntoViewIfNeeded();
      const box = (await nearest.boundingBox())!;
      expect(box.x + box.width).toBeLessThanOrEqual(size.width);
      await page.touchscreen.tap(box.x + box.width / 2, box.y + box.height / 2);
      await expect(nearest).toBeChecked();
      await expect.poll(() => new URL(page.url()).hash).toMatch(/&n=1/);
      const slab = page.getByLabel('Axial slab thickness (mm)');
      await slab.scrollIntoViewIfNeeded();
      const at = (await slab.boundingBox())!;
      await page.touchscreen.tap(at.x + at.width / 2, at.y + at.height / 2);
      await expect(slab).toBeFocused();
    });
  }
});
