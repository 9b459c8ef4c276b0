import { expect, test } from '@playwright/test';
import { CLINICIAN, openViewer, phantomId, signIn } from './session';

test('look', async ({ page }) => {
  await page.setViewportSize({ width: 1366, height: 768 });
  await signIn(page, CLINICIAN.username);
  const id = await phantomId(page);
  page.on('console', (m) => console.log(m.text()));
  await openViewer(page, id);
  await page.waitForTimeout(1000);
  console.log(page.url());
  await page.screenshot({ path: '/tmp/ws-1366.png' });
  await expect(page.locator('#status')).toHaveText(/Ready/);
});
