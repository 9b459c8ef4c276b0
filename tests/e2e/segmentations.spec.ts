import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { expect, test, type Page } from '@playwright/test';
import { ctPhantomSlicerSegmentation, writePhantomMasks, writePhantomWithRegions } from '../../scripts/datasets/phantom';
import { CLINICIAN, LIVE_UPDATE_MS, openViewer, signedInContext, signIn, VIEWER, VIEWER_READY_MS } from './session';

/** A view's pixels as WebGL drew them (the workspace canvas under its tile), with its size and the CSS scale. */
function sliceCanvasInPage(selector: string): { width: number; height: number; scale: number; pixels: number[] } {
  const canvas = document.getElementById('views-canvas') as HTMLCanvasElement;
  const tile = document.querySelector(selector)!.getBoundingClientRect();
  const area = canvas.getBoundingClientRect();
  const scale = canvas.width / area.width;
  const copy = document.createElement('canvas');
  copy.width = Math.round(tile.width * scale);
  copy.height = Math.round(tile.height * scale);
  const context = copy.getContext('2d')!;
  const x = Math.round((tile.left - area.left) * scale);
  const y = Math.round((tile.top - area.top) * scale);
  context.drawImage(canvas, x, y, copy.width, copy.height, 0, 0, copy.width, copy.height);
  return { width: copy.width, height: copy.height, scale, pixels: Array.from(context.getImageData(0, 0, copy.width, copy.height).data) };
}

type Hue = 'blue' | 'orange' | 'green';
/** The segments' colours over grey (blue #3a7bd5, orange #e0a030, green #30c060), told apart from grey by their chroma. */
const hueOf = (r: number, g: number, b: number): Hue | null =>
  b - r > 40 ? 'blue' : r - b > 40 && r >= g ? 'orange' : g - r > 30 && g - b > 20 ? 'green' : null;

/** Where each hue lies in a slice view: its pixel count and mean position (fractions of the view's width and height). */
async function hues(page: Page, plane: string) {
  const selector = plane === '3d' ? '#view' : `[data-testid="${plane}-view"]`;
  const { width, height, scale, pixels } = await page.evaluate(sliceCanvasInPage, selector);
  const found: Partial<Record<Hue, { n: number; x: number; y: number; at: { x: number; y: number } }>> = {};
  for (let i = 0; i < width * height; i++) {
    const hue = hueOf(pixels[4 * i]!, pixels[4 * i + 1]!, pixels[4 * i + 2]!);
    if (!hue) continue;
    const f = (found[hue] ??= { n: 0, x: 0, y: 0, at: { x: 0, y: 0 } });
    const [x, y] = [i % width, Math.floor(i / width)];
    f.n++;
    f.x += x / width;
    f.y += y / height;
    // One pixel of the hue, in CSS pixels of the tile (for the pointer).
    f.at = { x: x / scale, y: y / scale };
  }
  for (const f of Object.values(found)) {
    f.x /= f.n;
    f.y /= f.n;
  }
  return found;
}

test.describe('segmentations', () => {
  test('the phantom’s regions lie over every plane on the side their letters name; the legend, "Go to", the readout, hide and show, opacity and outline', async ({
    page,
  }) => {
    await page.setViewportSize({ width: 1100, height: 720 });
    await signIn(page, CLINICIAN.username);
    const href = await page.getByRole('link', { name: 'E2E segmented phantom', exact: true }).getAttribute('href');
    await openViewer(page, new URL(href!, 'http://x').searchParams.get('id')!);
    await expect(page.locator('#seg-status')).toHaveText('Phantom regions: 4 segment(s).');
    const legend = page.getByRole('list', { name: 'Segments' });
    await expect(legend.getByRole('listitem')).toHaveCount(4);
    await expect(legend.getByRole('listitem').first()).toContainText(/Right lateral ventricle.*\d+(\.\d+)? mL.* ± .* HU/s);

    // The ventricles at the centre: the right one on the screen's left of the axial view (radiological convention).
    await page.getByRole('button', { name: 'Go to Right lateral ventricle' }).click();
    await expect.poll(async () => Object.keys(await hues(page, 'axial')).sort()).toEqual(['blue', 'orange']);
    const axial = await hues(page, 'axial');
    expect(axial.blue!.x).toBeLessThan(0.5);
    expect(axial.orange!.x).toBeGreaterThan(0.5);
    const coronal = await hues(page, 'coronal');
    expect(coronal.blue!.x).toBeLessThan(coronal.orange!.x);

    // The 3D view draws the segments in their colours (the study faint, or hidden), or the study alone.
    await expect.poll(async () => (await hues(page, '3d')).blue?.n ?? 0).toBeGreaterThan(0);
    await page.getByLabel('Segments in the 3D view').selectOption('only');
    await expect.poll(async () => (await hues(page, '3d')).blue?.n ?? 0).toBeGreaterThan(0);
    await page.getByLabel('Segments in the 3D view').selectOption('off');
    await expect.poll(async () => (await hues(page, '3d')).blue?.n ?? 0).toBe(0);
    await page.getByLabel('Segments in the 3D view').selectOption('only');

    // The bead is right, anterior and superior: left of the axial and coronal views, up in the coronal, left (A) in the sagittal.
    await page.getByRole('button', { name: 'Go to Right-anterior-superior bead' }).click();
    await expect.poll(async () => (await hues(page, 'axial')).green?.n ?? 0).toBeGreaterThan(0);
    const bead = { axial: await hues(page, 'axial'), coronal: await hues(page, 'coronal'), sagittal: await hues(page, 'sagittal') };
    expect(bead.axial.green!.x).toBeLessThan(0.5);
    expect(bead.axial.green!.y).toBeLessThan(0.5);
    expect(bead.coronal.green!.x).toBeLessThan(0.5);
    expect(bead.coronal.green!.y).toBeLessThan(0.5);
    expect(bead.sagittal.green!.x).toBeLessThan(0.5);

    // The readout under the pointer names the segment there.
    const tile = page.getByTestId('axial-view');
    await tile.hover({ position: bead.axial.green!.at });
    await expect(tile.locator('.ws-value')).toContainText('Right-anterior-superior bead');

    // Hidden, it goes from every view; shown again, it is back.
    const shown = page.getByRole('checkbox', { name: 'Right-anterior-superior bead' });
    await shown.uncheck();
    await expect.poll(async () => (await hues(page, 'axial')).green?.n ?? 0).toBe(0);
    await expect(tile.locator('.ws-value')).not.toContainText('bead');
    await shown.check();
    await expect.poll(async () => (await hues(page, 'axial')).green?.n ?? 0).toBe(bead.axial.green!.n);

    // "Only this one" hides the others; outline draws fewer pixels than the fill; opacity 0 draws none.
    await page.getByRole('button', { name: 'Only this one: Right-anterior-superior bead' }).click();
    await expect(page.getByRole('checkbox', { name: 'Midline vessel' })).not.toBeChecked();
    await page.getByLabel('Segmentation drawing').selectOption('outline');
    await expect.poll(async () => (await hues(page, 'axial')).green?.n ?? 0).toBeLessThan(bead.axial.green!.n);
    expect((await hues(page, 'axial')).green?.n ?? 0).toBeGreaterThan(0);

    // The link keeps the layer (view state 3): the segmentation, what is hidden, a changed colour, the drawing, opacity, the 3D choice.
    await page.getByLabel('Colour of Midline vessel').fill('#112233');
    await page.getByLabel('Segmentation opacity').fill('0.8');
    await expect.poll(() => new URL(page.url()).hash).toMatch(/&z=[0-9a-f]{24},0\.8,o,s&h=1:3&q=3:112233/);
    const link = page.url();
    const again = await page.context().newPage();
    try {
      await again.setViewportSize({ width: 1100, height: 720 });
      await again.goto(link);
      await expect(again.locator('#seg-status')).toHaveText('Phantom regions: 4 segment(s).', { timeout: VIEWER_READY_MS });
      await expect(again.getByLabel('Segmentation drawing')).toHaveValue('outline');
      await expect(again.getByLabel('Segments in the 3D view')).toHaveValue('only');
      await expect(again.getByLabel('Segmentation opacity')).toHaveValue('0.8');
      await expect(again.getByRole('checkbox', { name: 'Midline vessel' })).not.toBeChecked();
      await expect(again.getByRole('checkbox', { name: 'Right-anterior-superior bead' })).toBeChecked();
      await expect(again.getByLabel('Colour of Midline vessel')).toHaveValue('#112233');
      await expect.poll(async () => Object.keys(await hues(again, 'axial'))).toEqual(['green']);
    } finally {
      await again.close();
    }
    await page.getByLabel('Segmentation opacity').fill('0');
    await expect.poll(async () => Object.keys(await hues(page, 'axial'))).toEqual([]);
  });
});

test.describe('verdicts on segments', () => {
  test('two reviewers see each other’s verdicts without a reload; a viewer reads them and gives none', async ({ browser }) => {
    const markLabel = `Leak ${Date.now().toString(36)}`;
    const open = async (username: string, withMark = false) => {
      const { context, page } = await signedInContext(browser, username);
      const href = await page.getByRole('link', { name: 'E2E segmented phantom', exact: true }).getAttribute('href');
      const id = new URL(href!, 'http://x').searchParams.get('id')!;
      if (withMark) {
        // A mark near the bead, to point a verdict at.
        const made = await page.request.post(`/api/datasets/${id}/marks`, {
          headers: { Origin: new URL(page.url()).origin },
          data: { id: crypto.randomUUID(), kind: 'point', points: [[0, 0, 0]], label: markLabel, colour: '#ff00ff' },
        });
        expect(made.status()).toBe(201);
      }
      await openViewer(page, id);
      await expect(page.locator('#seg-status')).toHaveText('Phantom regions: 4 segment(s).');
      return { context, page };
    };
    const a = await open(CLINICIAN.username, true);
    const b = await open('e2e-reviewer');
    const bead = (page: Page) => page.locator('#seg-legend li[data-segment="4"]');
    try {
      await a.page.getByLabel('Your verdict on Right-anterior-superior bead').selectOption('correct');
      await a.page.getByLabel('Comment on Right-anterior-superior bead').fill('Its upper edge is two voxels short.');
      await a.page.getByLabel('Mark showing where on Right-anterior-superior bead').selectOption({ label: `Point · “${markLabel}”` });
      await a.page.getByRole('button', { name: 'Save verdict on Right-anterior-superior bead' }).click();
      await expect(a.page.locator('#seg-status')).toHaveText('Your verdict on Right-anterior-superior bead is saved.');
      // The other reviewer's page hears of it through the room.
      await expect(bead(b.page)).toContainText('e2e-clinician: Needs correction: Its upper edge is two voxels short.', {
        timeout: LIVE_UPDATE_MS,
      });
      // The verdict points at its mark: the other reviewer goes to it from the legend.
      await b.page
        .getByRole('button', { name: `Show e2e-clinician's mark on Right-anterior-superior bead: Point · “${markLabel}”` })
        .click();
      await expect(b.page.locator('#marks-list li[data-highlighted="true"]', { hasText: markLabel })).toBeVisible();
      await b.page.getByLabel('Your verdict on Right-anterior-superior bead').selectOption('accept');
      await b.page.getByRole('button', { name: 'Save verdict on Right-anterior-superior bead' }).click();
      await expect(bead(a.page)).toContainText('Verdicts: 1 accepted, 1 needs correction', { timeout: LIVE_UPDATE_MS });
      await expect(bead(a.page)).toContainText('e2e-reviewer: Accepted');
      // The reviewer's own verdict stays chosen in their legend.
      await expect(a.page.getByLabel('Your verdict on Right-anterior-superior bead')).toHaveValue('correct');

      // The sheet sums them per segment, exports them, and opens the viewer on the segment.
      const id = new URL(a.page.url()).searchParams.get('id')!;
      await a.page.goto(`/feedback/?id=${encodeURIComponent(id)}`);
      const row = a.page.getByRole('row', { name: /Phantom regions Right-anterior-superior bead/ });
      await expect(row.getByRole('cell')).toHaveText([
        'Phantom regions',
        'Right-anterior-superior bead',
        '1',
        '1',
        '0',
        'e2e-reviewer (Accepted), e2e-clinician (Needs correction)',
        'Open this view',
      ]);
      await expect(
        a.page
          .getByRole('row', { name: /Phantom regions Midline vessel/ })
          .getByRole('cell')
          .nth(2),
      ).toHaveText('0');
      const download = a.page.waitForEvent('download');
      await a.page.getByRole('link', { name: 'Download the verdicts (CSV)' }).click();
      const csv = await (await download).createReadStream();
      let text = '';
      for await (const chunk of csv) text += chunk;
      expect(text).toContain(
        '"Phantom regions","4","Right-anterior-superior bead","e2e-clinician","Needs correction","Its upper edge is two voxels short."',
      );
      expect(text).toContain('"Phantom regions","4","Right-anterior-superior bead","e2e-reviewer","Accepted",""');
      await a.page.getByRole('link', { name: 'Open this view on Right-anterior-superior bead (Phantom regions)' }).click();
      await expect(a.page.locator('#seg-status')).toHaveText('Showing Right-anterior-superior bead of Phantom regions.', {
        timeout: VIEWER_READY_MS,
      });
      await expect(a.page.locator('#seg-legend li[data-segment="4"]')).toHaveAttribute('data-highlighted', 'true');
      await expect.poll(async () => (await hues(a.page, 'axial')).green?.n ?? 0).toBeGreaterThan(0);
    } finally {
      await a.context.close();
      await b.context.close();
    }
    const viewer = await open(VIEWER.username);
    try {
      await expect(bead(viewer.page)).toContainText('Verdicts: 1 accepted, 1 needs correction');
      await expect(viewer.page.getByLabel('Your verdict on Right-anterior-superior bead')).toHaveCount(0);
    } finally {
      await viewer.context.close();
    }
  });
});

test.describe('a segmentation opened from this computer', () => {
  test('a label map and its names chosen beside a local study are converted here and drawn over it, with nothing sent and nothing to review', async ({
    page,
  }) => {
    const dir = mkdtempSync(join(tmpdir(), 'tessera-local-labels-'));
    try {
      const files = writePhantomWithRegions(dir, [48, 48, 36]);
      const sent: string[] = [];
      page.on('request', (r) => {
        if (r.method() !== 'GET' || r.postDataBuffer()) sent.push(`${r.method()} ${r.url()}`);
      });
      await page.goto('/viewer/?local');
      await page.getByLabel('Label map or DICOM SEG (optional)').setInputFiles(files.labels);
      await page.getByLabel('Label names (optional)').setInputFiles(files.names);
      await page.getByLabel('Study files').setInputFiles(files.study);
      await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
      await expect(page.locator('#seg-status')).toHaveText('phantom-labels.nii: 4 segment(s).');
      await page.getByRole('button', { name: 'Go to Right lateral ventricle' }).click();
      await expect.poll(async () => Object.keys(await hues(page, 'axial')).sort()).toEqual(['blue', 'orange']);
      await expect(page.getByLabel('Your verdict on Right lateral ventricle')).toHaveCount(0);
      expect(sent).toEqual([]);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });

  test('the masks of a segmentation (a file a segment, as TotalSegmentator writes them), chosen together, are drawn as one segmentation named by its files', async ({
    page,
  }) => {
    const dir = mkdtempSync(join(tmpdir(), 'tessera-local-masks-'));
    try {
      const dims: [number, number, number] = [48, 48, 36];
      const files = writePhantomWithRegions(dir, dims);
      await page.goto('/viewer/?local');
      await page.getByLabel('Label map or DICOM SEG (optional)').setInputFiles(writePhantomMasks(dir, dims));
      await page.getByLabel('Study files').setInputFiles(files.study);
      await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
      await expect(page.locator('#seg-status')).toHaveText('4 masks: 4 segment(s).');
      await page.getByRole('button', { name: 'Go to left_lateral_ventricle' }).click();
      await expect.poll(async () => Object.keys(await hues(page, 'axial')).length).toBeGreaterThan(0);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });

  test('a 3D Slicer segmentation chosen beside a local study is drawn with the names and colours of its own header', async ({ page }) => {
    const dir = mkdtempSync(join(tmpdir(), 'tessera-local-slicer-'));
    try {
      const dims: [number, number, number] = [48, 48, 36];
      const files = writePhantomWithRegions(dir, dims);
      const seg = join(dir, 'phantom.seg.nrrd');
      writeFileSync(seg, ctPhantomSlicerSegmentation(dims));
      await page.goto('/viewer/?local');
      await page.getByLabel('Label map or DICOM SEG (optional)').setInputFiles(seg);
      await page.getByLabel('Study files').setInputFiles(files.study);
      await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
      await expect(page.locator('#seg-status')).toHaveText('phantom.seg.nrrd: 4 segment(s).');
      // What each segment is, from Slicer's terminology, beside its figures.
      await expect(page.locator('#seg-legend li[data-segment="4"] .seg-figures')).toContainText('Marker');
      await page.getByRole('button', { name: 'Go to Left lateral ventricle' }).click();
      await expect.poll(async () => Object.keys(await hues(page, 'axial')).sort()).toEqual(['blue', 'orange']);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });
});
