import { expect, test } from '@playwright/test';

test.describe('home page', () => {
  test('shows the health of D1 and R2 as reported by the API', async ({ page }) => {
    const cspViolations: string[] = [];
    page.on('console', (message) => {
      if (/Content Security Policy/i.test(message.text())) cspViolations.push(message.text());
    });
    await page.goto('/');
    await expect(page.getByRole('heading', { level: 1, name: 'Tessera' })).toBeVisible();
    const status = page.getByRole('status');
    await expect(status).toHaveText(/^D1 ok \(\d+ ms\) · R2 ok \(\d+ ms\)$/);
    await expect(status).toHaveAttribute('data-state', 'ok');
    expect(cspViolations).toEqual([]);
  });

  test('serves pages with the security headers', async ({ request }) => {
    const response = await request.get('/');
    expect(response.status()).toBe(200);
    const headers = response.headers();
    expect(headers['content-security-policy']).toContain("script-src 'self'");
    expect(headers['content-security-policy']).toContain("object-src 'none'");
    expect(headers['x-content-type-options']).toBe('nosniff');
    expect(headers['cross-origin-opener-policy']).toBe('same-origin');
  });

  test('answers a missing page with the site 404 and the headers', async ({ page }) => {
    const response = await page.goto('/no-such-page');
    expect(response?.status()).toBe(404);
    await expect(page.getByRole('heading', { name: 'Page not found' })).toBeVisible();
    expect(response?.headers()['content-security-policy']).toContain("frame-ancestors 'none'");
  });
});
