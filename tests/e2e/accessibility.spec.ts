import AxeBuilder from '@axe-core/playwright';
import { expect, test, type Page } from '@playwright/test';
import { fromRoot } from '../../scripts/lib/paths';
import { CLINICIAN, phantomId, signedInContext, VIEWER_READY_MS, SHEET_READY_MS } from './session';

const password = process.env['E2E_PASSWORD']!;

/**
 * Serious and critical axe violations on the page as it is now, with the rule that a control's
 * accessible name contain its visible text (`label-content-name-mismatch`, off by default) on.
 */
async function seriousViolations(page: Page): Promise<string[]> {
  const results = await new AxeBuilder({ page }).options({ rules: { 'label-content-name-mismatch': { enabled: true } } }).analyze();
  return results.violations
    .filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${v.id}: ${v.nodes.map((n) => n.target.join(' ')).join(', ')}`);
}

test.describe('accessibility (axe)', () => {
  test('the sign-in page, the dataset list, the viewer and the feedback sheet have no serious or critical violation', async ({ page }) => {
    await page.goto('/');
    await expect(page.getByRole('button', { name: 'Sign in' })).toBeVisible();
    expect(await seriousViolations(page)).toEqual([]);
    await page.getByLabel('Username').fill('e2e-clinician');
    await page.getByLabel('Password', { exact: true }).fill(password);
    await page.getByRole('button', { name: 'Sign in' }).click();
    await page.getByRole('link', { name: 'E2E CT phantom', exact: true }).waitFor();
    expect(await seriousViolations(page)).toEqual([]);
    await page.getByRole('link', { name: 'E2E CT phantom', exact: true }).click();
    await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    expect(await seriousViolations(page)).toEqual([]);
    // The feedback sheet, with at least one entry in its table and charts.
    await page.getByLabel('Comments').fill('Accessibility check entry');
    await page.getByRole('button', { name: 'Submit feedback' }).click();
    await expect(page.getByText('Success: your feedback was saved.')).toBeVisible();
    await page.getByRole('link', { name: /All feedback for this study/ }).click();
    await expect(page.locator('body[data-sheet-ready="true"]')).toBeAttached({ timeout: SHEET_READY_MS });
    await expect(page.locator('#sheet tbody tr').first()).toBeVisible();
    expect(await seriousViolations(page)).toEqual([]);
  });

  test('the local-study page before a study is chosen, after a file it cannot open, and with a study open', async ({ page }) => {
    await page.goto('/viewer/?local');
    await expect(page.getByRole('heading', { name: 'Open a local study' })).toBeVisible();
    expect(await seriousViolations(page)).toEqual([]);
    await page
      .getByLabel('Study files')
      .setInputFiles({ name: 'scan.nii', mimeType: 'application/octet-stream', buffer: Buffer.from('not a NIfTI file') });
    await expect(page.locator('body')).toHaveAttribute('data-local-open', 'error', { timeout: VIEWER_READY_MS });
    expect(await seriousViolations(page)).toEqual([]);
    await page.getByLabel('Study files').setInputFiles(fromRoot('samples', 'ch2.nii.gz'));
    await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    expect(await seriousViolations(page)).toEqual([]);
  });

  test('the viewer while its study loads', async ({ browser }) => {
    const { context, page } = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(page);
    // The study's pages are held back, so the page stays in its loading state while axe looks.
    let release!: () => void;
    const held = new Promise<void>((resolve) => (release = resolve));
    await page.route('**/montages/**', async (route) => {
      await held;
      await route.continue();
    });
    await page.goto(`/viewer/?id=${encodeURIComponent(id)}`);
    await expect(page.locator('#progress')).toBeVisible();
    expect(await seriousViolations(page)).toEqual([]);
    release();
    await expect(page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    await context.close();
  });

  test('the renderer lab and the 404 page too', async ({ page }) => {
    for (const path of ['/lab/raycaster/', '/no-such-page']) {
      await page.goto(path);
      expect(await seriousViolations(page), path).toEqual([]);
    }
  });
});
