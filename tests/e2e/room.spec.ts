import { expect, test, type Page } from '@playwright/test';
import { decodeViewState } from '../../contracts/view-state';
import { CLINICIAN, LIVE_UPDATE_MS, openViewer, phantomId, signedInContext, VIEWER } from './session';

/** The camera a page shows now, from the view state it keeps in its address. */
const cameraOf = async (page: Page) => decodeViewState(new URL(page.url()).hash).camera;

test.describe('the live reading room', () => {
  test('both readers are present; one presents, the other follows and sees the same camera, then leaves follow mode by moving', async ({
    browser,
  }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const b = await signedInContext(browser, VIEWER.username);
    await openViewer(b.page, id);
    for (const page of [a.page, b.page]) await expect(page.locator('#room-state')).toHaveText('Live: changes arrive as they happen.');
    const people = (page: Page) => page.getByRole('list', { name: 'Who is looking at this study now' });
    await expect(people(a.page)).toContainText(VIEWER.username);
    await expect(people(b.page)).toContainText(CLINICIAN.username);

    await a.page.getByRole('button', { name: 'Present my view' }).click();
    await expect(a.page.getByRole('button', { name: 'Stop presenting' })).toHaveAttribute('aria-pressed', 'true');
    await b.page.getByRole('button', { name: `Follow ${CLINICIAN.username}` }).click();
    await expect(b.page.locator('#follow-state')).toContainText(`Following ${CLINICIAN.username}`);
    await expect(people(a.page)).toContainText(`followed by ${VIEWER.username}`);

    // The presenter turns the volume: the follower's camera goes with it.
    const before = JSON.stringify(await cameraOf(a.page));
    expect(JSON.stringify(await cameraOf(b.page))).toBe(before);
    await a.page.getByRole('button', { name: 'Left', exact: true }).click();
    await expect.poll(async () => JSON.stringify(await cameraOf(a.page)), { timeout: LIVE_UPDATE_MS }).not.toBe(before);
    const presenterCamera = JSON.stringify(await cameraOf(a.page));
    await expect.poll(async () => JSON.stringify(await cameraOf(b.page)), { timeout: LIVE_UPDATE_MS }).toBe(presenterCamera);

    // Any move of the follower's own stops following, and says so.
    const box = (await b.page.locator('#view').boundingBox())!;
    await b.page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await b.page.mouse.down();
    await b.page.mouse.move(box.x + box.width / 2 + 40, box.y + box.height / 2);
    await b.page.mouse.up();
    await expect(b.page.locator('#follow-state')).toHaveText(`You stopped following ${CLINICIAN.username} (you moved the view).`);
    await expect(people(a.page)).not.toContainText('followed by');
    await a.context.close();
    await b.context.close();
  });

  test('where WebSockets are refused, the page says so and keeps up by polling', async ({ browser }) => {
    const context = await browser.newContext();
    const page = await context.newPage();
    // A proxy that refuses WebSockets: every room connection is closed at once.
    await page.routeWebSocket(/\/room$/, (ws) => ws.close());
    const { context: other, page: author } = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(author);
    await page.goto('/');
    await page.getByLabel('Username').fill(VIEWER.username);
    await page.getByLabel('Password', { exact: true }).fill(process.env['E2E_PASSWORD']!);
    await page.getByRole('button', { name: 'Sign in' }).click();
    await expect(page.getByRole('heading', { name: 'Your datasets' })).toBeVisible();
    await openViewer(page, id);
    await expect(page.locator('#room-state')).toHaveText(
      /not available on this network; the page checks for changes every 2 seconds instead/,
      { timeout: LIVE_UPDATE_MS },
    );
    // A mark made elsewhere still arrives.
    const made = await author.request.post(`/api/datasets/${id}/marks`, {
      headers: { Origin: new URL(author.url()).origin },
      data: { id: crypto.randomUUID(), kind: 'point', points: [[0, 0, 0]], label: `Polled ${Date.now().toString(36)}`, colour: '#00ff00' },
    });
    expect(made.status()).toBe(201);
    const { mark } = (await made.json()) as { mark: { label: string } };
    await expect(page.locator('#marks-list li', { hasText: mark.label })).toBeVisible({ timeout: LIVE_UPDATE_MS });
    await context.close();
    await other.close();
  });
});
