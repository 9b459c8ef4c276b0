import { expect, test } from '@playwright/test';
import { SAMPLE_VIEW as VIEW } from '../../scripts/lib/sample-view';
import { CLINICIAN, phantomId, signedInContext, SHEET_READY_MS } from './session';

test.describe('the feedback sheet with many entries', () => {
  test('pages the table and draws the ranks as a distribution and a moving mean once entries are too many to label', async ({
    browser,
  }) => {
    const { context, page } = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(page);
    const origin = new URL(page.url()).origin;
    // 120 entries, 12 at a time.
    for (let batch = 0; batch < 10; batch++) {
      const sent = await Promise.all(
        Array.from({ length: 12 }, (_, i) =>
          page.request.post(`/api/datasets/${id}/feedback`, {
            headers: { Origin: origin, 'Idempotency-Key': crypto.randomUUID() },
            data: {
              name: `Bulk reviewer ${batch}-${i}`,
              email: 'bulk@example.org',
              phone: '',
              quality: 1 + ((batch * 12 + i) % 100),
              feature: 50,
              comments: 'bulk',
              view: VIEW,
            },
          }),
        ),
      );
      expect(sent.map((r) => r.status())).toEqual(Array(12).fill(201));
    }
    const total = ((await (await page.request.get(`/api/datasets/${id}/feedback?limit=1`)).json()) as { total: number }).total;
    expect(total).toBeGreaterThanOrEqual(120);

    await page.goto(`/feedback/?id=${id}`);
    await expect(page.locator('body[data-sheet-ready="true"]')).toBeAttached({ timeout: SHEET_READY_MS });
    await expect(page.locator(`body[data-entries="${total}"]`)).toBeAttached();
    const pages = Math.ceil(total / 100);
    await expect(page.locator('#page-info')).toHaveText(`Page 1 of ${pages}`);
    await expect(page.locator('#sheet tbody tr')).toHaveCount(100);
    await expect(page.getByRole('button', { name: 'Previous page' })).toBeDisabled();
    await page.getByRole('button', { name: 'Next page' }).click();
    await expect(page.locator('#page-info')).toHaveText(`Page 2 of ${pages}`);
    await expect(page.locator('#sheet tbody tr')).toHaveCount(pages === 2 ? total - 100 : 100);
    await page.getByLabel('Rows per page').selectOption('500');
    await expect(page.locator('#page-info')).toHaveText(`Page 1 of ${Math.ceil(total / 500)}`);
    // A filter goes back to the first page of what matches.
    await page.getByLabel('Filter').fill('Bulk reviewer 3-');
    await expect(page.locator('#sheet tbody tr')).toHaveCount(12);

    await expect(page.locator('#line-chart')).toHaveAttribute('data-mode', 'trend');
    await expect(page.locator('#line-chart')).toHaveAttribute(
      'aria-label',
      new RegExp(`of ${total} entries, over time, as a moving mean of 20 entries`),
    );
    await expect(page.locator('#column-chart')).toHaveAttribute('data-mode', 'distribution');
    await expect(page.locator('#column-chart')).toHaveAttribute('data-points', '10');
    await context.close();
  });
});
