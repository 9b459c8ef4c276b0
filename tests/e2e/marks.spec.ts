import { expect, test, type Page } from '@playwright/test';
import type { DatasetDetail } from '../../contracts/api/datasets';
import type { Mark } from '../../contracts/api/marks';
import { codesOfPages } from '../../scripts/lib/montage-codes';
import { arrayReader } from '../../site/src/raycaster/volume-data';
import { regionStats, type RegionStats } from '../../site/src/viewer/marks-model';
import { CLINICIAN, LIVE_UPDATE_MS, openViewer, phantomId, signedInContext, signInAdmin, VIEWER, VIEWER_READY_MS } from './session';

/** Drags with the left button across a slice view, from its centre by (dx, dy) CSS pixels. */
async function dragIn(page: Page, view: string, dx: number, dy: number): Promise<void> {
  const box = (await page.getByTestId(`${view}-view`).boundingBox())!;
  const x = box.x + box.width / 2;
  const y = box.y + box.height / 2;
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + dx / 2, y + dy / 2);
  await page.mouse.move(x + dx, y + dy);
  await page.mouse.up();
}

/**
 * A region's statistics computed outside the browser: the study's pages fetched through the API,
 * decoded with pngjs, and the same statistics function run on those codes, written as the list writes them.
 */
async function referenceStats(page: Page, id: string, mark: Mark): Promise<RegionStats> {
  const detail = (await (await page.request.get(`/api/datasets/${id}`)).json()) as DatasetDetail;
  const files = await Promise.all(detail.pages.map(async (p) => new Uint8Array(await (await page.request.get(p.url)).body())));
  const m = detail.manifest;
  const codes = codesOfPages(m, files);
  const codeMax = m.encoding.kind === 'gray16' ? 65535 : 255;
  const stats = regionStats(
    {
      dims: m.dims,
      spacing: m.spacing,
      axes: m.orientation.axes,
      origin: m.orientation.origin,
      reader: arrayReader(codes, m.dims),
      sixteenBit: codeMax === 65535,
      domain: { min: m.value.intercept, max: codeMax * m.value.slope + m.value.intercept },
    },
    mark,
  );
  expect(stats).not.toBeNull();
  return stats!;
}

const format = (v: number, unit: string) => `${Number.isInteger(v) ? v : v.toFixed(1)} ${unit}`;
const statsText = (s: RegionStats, unit: string) =>
  `Mean ${format(s.mean, unit)}, SD ${format(s.sd, unit)}, min ${format(s.min, unit)}, max ${format(s.max, unit)} over ${s.voxels} voxels`;

const unique = (prefix: string) => `${prefix} ${Date.now().toString(36)}`;

test.describe('marks', () => {
  test('a clinician measures with a ruler and marks a region; a viewer sees both with the same figures and cannot make one; deleted marks go for everyone', async ({
    browser,
  }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const b = await signedInContext(browser, VIEWER.username);
    await openViewer(b.page, id);
    await expect(b.page.getByText('Your role lets you read marks, not make them.')).toBeVisible();
    await expect(b.page.getByRole('radio', { name: 'Ruler (drag)' })).toBeHidden();

    const label = unique('E2E ruler');
    await a.page.getByRole('radio', { name: 'Ruler (drag)' }).check();
    await a.page.getByLabel('Label of the next mark').fill(label);
    const crosshairBefore = await a.page.getByTestId('axial-view').locator('.ws-info').getAttribute('data-mm');
    await dragIn(a.page, 'axial', 80, 0);
    await expect(a.page.locator('#marks-status')).toHaveText(/^Saved: Ruler · “E2E ruler \w+” · \d+\.\d mm\.$/);
    // Drawing a mark leaves the crosshair where it was.
    expect(await a.page.getByTestId('axial-view').locator('.ws-info').getAttribute('data-mm')).toBe(crosshairBefore);
    const item = (page: Page) => page.locator('#marks-list li').filter({ hasText: label });
    const text = (await item(a.page)
      .getByRole('button', { name: /^Go to/ })
      .textContent())!;
    await expect(a.page.getByTestId('axial-view').locator('.ws-marks line')).toHaveCount(1);

    // The viewer's page learns of it without a reload, with the same length, drawn on the same slice.
    await expect(item(b.page).getByRole('button', { name: `Go to ${text}` })).toBeVisible({ timeout: LIVE_UPDATE_MS });
    await expect(item(b.page)).toContainText(`by ${CLINICIAN.username}`);
    await expect(b.page.getByTestId('axial-view').locator('.ws-marks line')).toHaveCount(1);
    await expect(item(b.page).getByRole('button', { name: /^Delete/ })).toHaveCount(0);

    // A region: its statistics are computed on each side from the stored codes, and agree.
    const region = unique('E2E region');
    await a.page.getByRole('radio', { name: 'Ellipse region (drag from its centre)' }).check();
    await a.page.getByLabel('Label of the next mark').fill(region);
    await dragIn(a.page, 'axial', 30, 20);
    await expect(a.page.locator('#marks-list li', { hasText: region })).toBeVisible();
    const statsA = (await a.page.locator('#marks-list li', { hasText: region }).locator('.meta').textContent())!;
    expect(statsA).toMatch(/Mean -?[\d.]+ HU, SD [\d.]+ HU, min -?[\d.]+ HU, max -?[\d.]+ HU over \d+ voxels/);
    await expect(b.page.locator('#marks-list li', { hasText: region }).locator('.meta')).toHaveText(statsA, { timeout: LIVE_UPDATE_MS });

    // And they equal a reference computed here, on the codes of the pages decoded with pngjs.
    const regionMark = ((await (await b.page.request.get(`/api/datasets/${id}/marks`)).json()) as { marks: Mark[] }).marks.find(
      (m) => m.label === region,
    )!;
    expect(statsA).toContain(statsText(await referenceStats(b.page, id, regionMark), 'HU'));

    // Going to a mark moves the crosshair to it.
    await b.page.getByRole('button', { name: `Go to ${text}` }).click();
    await expect(b.page.locator(`.ws-marks [data-mark]`).first()).toBeAttached();

    // The author deletes the ruler: it leaves the other page too.
    await item(a.page)
      .getByRole('button', { name: /^Delete the mark/ })
      .click();
    await expect(a.page.locator('#marks-status')).toHaveText(/^Deleted: Ruler/);
    await expect(item(b.page)).toHaveCount(0, { timeout: LIVE_UPDATE_MS });
    await expect(b.page.getByTestId('axial-view').locator('.ws-marks line')).toHaveCount(0);
    await a.context.close();
    await b.context.close();
  });

  test('feedback cites a mark: the sheet says so, and its "Open this view" shows the mark highlighted', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const label = unique('E2E cited');
    await a.page.getByRole('radio', { name: 'Point', exact: true }).check();
    await a.page.getByLabel('Label of the next mark').fill(label);
    await dragIn(a.page, 'axial', 0, 0);
    await expect(a.page.locator('#marks-status')).toHaveText(`Saved: Point · “${label}”.`);
    const comment = unique('Cites a mark');
    await a.page.getByRole('checkbox', { name: `Point · “${label}”` }).check();
    await a.page.getByLabel('Comments').fill(comment);
    await a.page.getByRole('button', { name: 'Submit feedback' }).click();
    await expect(a.page.getByText('Success: your feedback was saved.')).toBeVisible();
    await expect(a.page.getByRole('checkbox', { name: `Point · “${label}”` })).not.toBeChecked();

    await a.page.goto(`/feedback/?id=${id}`);
    const row = a.page.locator('#sheet tbody tr', { hasText: comment });
    await expect(row).toContainText('1 mark cited');
    await row.getByRole('link', { name: /^Open this view/ }).click();
    await expect(a.page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    const item = a.page.locator('#marks-list li[data-highlighted="true"]');
    await expect(item).toHaveCount(1);
    await expect(item).toContainText(label);
    const markId = await item.getAttribute('data-mark');
    await expect(a.page.getByTestId('axial-view').locator(`.ws-marks circle[data-mark="${markId}"]`)).toHaveAttribute('stroke-width', '3');
    await a.context.close();
  });

  test('an admin deletes a clinician’s mark and it leaves the clinician’s page; going to a mark centres the 3D view on it', async ({
    browser,
  }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const label = unique('E2E moderated');
    await a.page.getByRole('radio', { name: 'Point', exact: true }).check();
    await a.page.getByLabel('Label of the next mark').fill(label);
    await dragIn(a.page, 'axial', 40, -30);
    await expect(a.page.locator('#marks-status')).toHaveText(`Saved: Point · “${label}”.`);

    const adminContext = await browser.newContext();
    const admin = await adminContext.newPage();
    await signInAdmin(admin);
    await openViewer(admin, id);
    const item = admin.locator('#marks-list li', { hasText: label });
    await expect(item).toContainText(`by ${CLINICIAN.username}`);
    // Going to it: the crosshair moves there and the 3D view is centred on it.
    const before = new URL(admin.url()).hash;
    await item.getByRole('button', { name: /^Go to/ }).click();
    await expect.poll(() => new URL(admin.url()).hash).not.toBe(before);
    const view = (await admin.locator('#view').boundingBox())!;
    const circle = admin.locator('#view .ws-marks circle[stroke-width="3"]');
    await expect(circle).toHaveCount(1);
    const [cx, cy] = [Number(await circle.getAttribute('cx')), Number(await circle.getAttribute('cy'))];
    expect(Math.abs(cx - view.width / 2)).toBeLessThan(2);
    expect(Math.abs(cy - view.height / 2)).toBeLessThan(2);
    await item.getByRole('button', { name: /^Delete the mark/ }).click();
    await expect(admin.locator('#marks-status')).toHaveText(/^Deleted: Point/);
    await expect(a.page.locator('#marks-list li', { hasText: label })).toHaveCount(0, { timeout: LIVE_UPDATE_MS });
    await a.context.close();
    await adminContext.close();
  });

  test('a polygon region is drawn corner by corner, with its statistics; its author renames it', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const label = unique('E2E polygon');
    await a.page.getByRole('radio', { name: /^Polygon region/ }).check();
    await a.page.getByLabel('Label of the next mark').fill(label);
    const box = (await a.page.getByTestId('axial-view').boundingBox())!;
    const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
    for (const [dx, dy] of [
      [-30, -20],
      [30, -20],
      [20, 25],
      [-30, -20],
    ] as const)
      await a.page.mouse.click(x + dx, y + dy);
    await expect(a.page.locator('#marks-status')).toHaveText(new RegExp(`^Saved: Polygon · “${label}” · \\d+\\.\\d mm²\\.$`));
    const item = a.page.locator('#marks-list li', { hasText: label });
    await expect(item.locator('.meta')).toContainText(/Mean -?[\d.]+ HU, SD [\d.]+ HU, min -?[\d.]+ HU, max -?[\d.]+ HU over \d+ voxels/);
    await expect(a.page.getByTestId('axial-view').locator('.ws-marks polygon')).toHaveCount(1);
    // The double click of the closing corner did not maximise the view.
    await expect(a.page.locator('#views')).not.toHaveAttribute('data-layout', 'maximised');

    await item.getByRole('button', { name: /^Rename the mark/ }).click();
    const dialog = a.page.getByRole('dialog', { name: 'Rename the mark' });
    await expect(dialog.getByLabel('Label of the mark')).toHaveValue(label);
    await dialog.getByLabel('Label of the mark').fill(`${label} renamed`);
    await dialog.getByRole('button', { name: 'Save' }).click();
    await expect(a.page.locator('#marks-list li', { hasText: `${label} renamed` })).toHaveCount(1);
    await a.context.close();
  });

  test('a surface point is put where a click on the 3D view meets the rendered surface', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const label = unique('E2E surface');
    await a.page.getByRole('radio', { name: 'Surface point (click the 3D view)' }).check();
    await a.page.getByLabel('Label of the next mark').fill(label);
    const box = (await a.page.locator('#view').boundingBox())!;
    await a.page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
    await expect(a.page.locator('#marks-status')).toHaveText(`Saved: Surface point · “${label}”.`);
    const mark = ((await (await a.page.request.get(`/api/datasets/${id}/marks`)).json()) as { marks: Mark[] }).marks.find(
      (m) => m.label === label,
    )!;
    expect(mark.kind).toBe('surface');
    // Drawn in the 3D view where it was clicked.
    const markerAt = a.page.locator(`#view .ws-marks circle[data-mark="${mark.id}"]`);
    await expect(markerAt).toHaveCount(1);
    expect(Math.abs(Number(await markerAt.getAttribute('cx')) - box.width / 2)).toBeLessThan(3);
    await a.context.close();
  });
});
