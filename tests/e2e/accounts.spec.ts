import AxeBuilder from '@axe-core/playwright';
import { expect, test, type Page } from '@playwright/test';
import { PASSWORD } from './session';

/** Signs in with one of the seeded one-time-password accounts not used yet (each try of a test uses its own). */
async function signInAsNewcomer(page: Page): Promise<string> {
  for (const n of [1, 2, 3]) {
    const username = `e2e-newcomer-${n}`;
    await page.goto('/');
    await page.getByLabel('Username').fill(username);
    await page.getByLabel('Password', { exact: true }).fill(PASSWORD);
    await page.getByRole('button', { name: 'Sign in' }).click();
    const form = page.getByRole('heading', { name: 'Choose your own password' });
    const refused = page.getByText('Wrong username or password.');
    await expect(form.or(refused)).toBeVisible();
    if (await form.isVisible()) return username;
  }
  throw new Error('every seeded newcomer account has been used');
}

test.describe('first sign-in', () => {
  test('a one-time password leads straight to choosing a password, refusals say why, then the datasets open', async ({ page }) => {
    await signInAsNewcomer(page);
    await expect(page.getByRole('heading', { name: 'Your datasets' })).toBeHidden();
    const results = await new AxeBuilder({ page }).analyze();
    expect(results.violations.filter((v) => v.impact === 'serious' || v.impact === 'critical').map((v) => v.id)).toEqual([]);
    const set = async (next: string, again = next) => {
      await page.getByLabel('One-time password').fill(PASSWORD);
      await page.getByLabel('New password', { exact: true }).fill(next);
      await page.getByLabel('New password again').fill(again);
      await page.getByRole('button', { name: 'Set my password' }).click();
    };
    await set('short one');
    await expect(page.getByRole('alert').filter({ hasText: 'Use at least 12 characters.' })).toBeVisible();
    await expect(page.getByLabel('Password strength')).toHaveAttribute('value', '1');
    await set('password1234');
    await expect(page.getByRole('alert').filter({ hasText: 'This password is too common; choose another.' })).toBeVisible();
    await set('violet lantern 42 quietly', 'violet lantern 42 quiet');
    await expect(page.getByRole('alert').filter({ hasText: 'The two new passwords differ' })).toBeVisible();
    await page.getByLabel('New password', { exact: true }).fill('violet lantern 42 quietly');
    await expect(page.getByText('Strong.')).toBeVisible();
    await set('violet lantern 42 quietly');
    await expect(page.getByRole('link', { name: 'E2E CT phantom', exact: true })).toBeVisible();
    // The one-time password is gone for good: a reload stays on the datasets.
    await page.reload();
    await expect(page.getByRole('link', { name: 'E2E CT phantom', exact: true })).toBeVisible();
    await expect(page.getByRole('heading', { name: 'Choose your own password' })).toBeHidden();
  });
});
