import { expect, test, type Page } from '@playwright/test';
import {
  canvasPixels,
  CLINICIAN,
  LIVE_UPDATE_MS,
  maxDifference,
  openViewer,
  phantomId,
  signedInContext,
  signInAdmin,
  VIEWER,
  VIEWER_READY_MS,
  SHEET_READY_MS,
} from './session';

/** Fills and submits the viewer's feedback form. */
async function submitFeedback(page: Page, comments: string, quality = '73', feature = '41'): Promise<void> {
  await page.getByLabel('Quality rank (1 to 100)').fill(quality);
  await page.getByLabel('Feature rank (1 to 100)').fill(feature);
  await page.getByLabel('Comments').fill(comments);
  await page.getByRole('button', { name: 'Submit feedback' }).click();
}

/** Rows of the dataset's feedback whose comments are exactly this, through the API. */
async function rowsWith(page: Page, id: string, comments: string): Promise<Array<Record<string, unknown>>> {
  const { entries } = JSON.parse(await fetchText(page, `/api/datasets/${id}/feedback?limit=500`)) as {
    entries: Array<Record<string, unknown>>;
  };
  return entries.filter((e) => e['comments'] === comments);
}

/** A GET from inside the page, with its session, as its own scripts would make it. */
function fetchText(page: Page, path: string): Promise<string> {
  return page.evaluate(async (p) => {
    const response = await fetch(p, { credentials: 'same-origin' });
    if (!response.ok) throw new Error(`${p}: HTTP ${response.status}`);
    return response.text();
  }, path);
}

const unique = (label: string) => `${label} ${Date.now().toString(36)}-${Math.random().toString(36).slice(2, 8)}`;

test.describe('feedback', () => {
  test('one reviewer submits; another browser sees it in the sheet and the charts (live, without a reload), and in the viewer panel', async ({
    browser,
  }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const b = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    // The form starts from the profile.
    await expect(a.page.getByLabel('Name', { exact: true })).toHaveValue(CLINICIAN.name);
    await expect(a.page.getByLabel('Email')).toHaveValue(CLINICIAN.email);
    await expect(a.page.getByLabel('Phone')).toHaveValue(CLINICIAN.phone);

    await b.page.goto(`/feedback/?id=${id}`);
    await expect(b.page.locator('body[data-sheet-ready="true"]')).toBeAttached({ timeout: SHEET_READY_MS });
    const pointsBefore = Number(await b.page.locator('#line-chart').getAttribute('data-points'));
    const other = await signedInContext(browser, CLINICIAN.username);
    await openViewer(other.page, id);

    const comment = unique('Live <b>check</b>');
    await submitFeedback(a.page, comment);
    await expect(a.page.getByText('Success: your feedback was saved.')).toBeVisible();
    const submittedAt = Date.now();
    // The inputs clear for the next entry; the view stays.
    await expect(a.page.getByLabel('Comments')).toHaveValue('');
    await expect(a.page.getByLabel('Quality rank (1 to 100)')).toHaveValue('50');

    const row = b.page.locator('#sheet tbody tr', { hasText: comment });
    await expect(row).toBeVisible({ timeout: LIVE_UPDATE_MS });
    await expect(b.page.locator('#line-chart')).toHaveAttribute('data-points', String(pointsBefore + 1), { timeout: LIVE_UPDATE_MS });
    await expect(b.page.locator('#column-chart')).toHaveAttribute('data-points', String(pointsBefore + 1), { timeout: LIVE_UPDATE_MS });
    await expect(other.page.locator('.feedback-panel .entries li', { hasText: comment })).toBeVisible({ timeout: LIVE_UPDATE_MS });
    expect(Date.now() - submittedAt).toBeLessThan(5_000);
    // Comments are text: the markup shows as typed and makes no element.
    await expect(row.locator('b')).toHaveCount(0);
    await expect(row).toContainText('<b>check</b>');
    await expect(row).toContainText(CLINICIAN.email);
    // The summary follows, and each chart exports as a PNG.
    await expect(b.page.locator('#summary tr[data-rank=quality] td').first()).toHaveText(String(pointsBefore + 1));
    const download = b.page.waitForEvent('download');
    await b.page.getByRole('button', { name: 'Save the column chart (PNG)' }).click();
    expect((await download).suggestedFilename()).toBe(`feedback-column-chart-${id}.png`);
    for (const c of [a, b, other]) await c.context.close();
  });

  test('"open this view" restores exactly the view the reviewer saw', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    // A view of its own: rotated and zoomed, another preset, a clip plane, finer sampling.
    await a.page.getByLabel('Preset', { exact: true }).selectOption({ label: 'CT-Muscle' });
    await a.page.locator('#view').focus();
    for (const key of ['ArrowLeft', 'ArrowLeft', 'ArrowUp', '+']) await a.page.keyboard.press(key);
    await a.page.getByLabel('Clip plane').check();
    await a.page.getByLabel('Plane depth').fill('30');
    await a.page.getByLabel('Samples per voxel').fill('2');
    await a.page.waitForTimeout(600);
    const seen = await canvasPixels(a.page);
    const comment = unique('Exact view');
    await submitFeedback(a.page, comment);
    await expect(a.page.getByText('Success: your feedback was saved.')).toBeVisible();
    const [stored] = await rowsWith(a.page, id, comment);
    const view = stored!['view'] as string;
    expect(view).toMatch(/^v=2&/);
    expect(view).toContain('&g=2x2,3d,-&');
    expect(view).toContain('&s=0.5&');

    const b = await signedInContext(browser, CLINICIAN.username);
    await b.page.goto(`/feedback/?id=${id}`);
    await b.page
      .locator('#sheet tbody tr', { hasText: comment })
      .getByRole('link', { name: /Open this view of/ })
      .click();
    await expect(b.page.locator('body[data-viewer-ready="true"]')).toBeAttached({ timeout: VIEWER_READY_MS });
    await b.page.waitForTimeout(600);
    // The page re-derives its address from the live renderer state: identical text, identical pixels.
    expect(decodeURIComponent(new URL(b.page.url()).hash.slice(1))).toBe(view);
    await expect(b.page.getByLabel('Clip plane')).toBeChecked();
    expect(maxDifference(await canvasPixels(b.page), seen)).toBeLessThanOrEqual(2);
    await a.context.close();
    await b.context.close();
  });

  test('a double submit, and a retry after a lost response, each make one row', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const double = unique('Double click');
    // Slow the answer so the second click lands while the first is in flight.
    await a.page.route('**/feedback', async (route) => {
      await new Promise((r) => setTimeout(r, 400));
      await route.continue();
    });
    await a.page.getByLabel('Comments').fill(double);
    await a.page.getByRole('button', { name: 'Submit feedback' }).dblclick();
    await expect(a.page.getByText('Success: your feedback was saved.')).toBeVisible();
    await a.page.unroute('**/feedback');
    expect(await rowsWith(a.page, id, double)).toHaveLength(1);

    // The server stores the entry but the answer is lost on the way back.
    const lost = unique('Lost answer');
    let dropped = false;
    await a.page.route('**/feedback', async (route) => {
      if (dropped) return route.continue();
      dropped = true;
      await route.fetch();
      await route.abort('connectionreset');
    });
    await submitFeedback(a.page, lost);
    await expect(a.page.getByText(/Not saved: the server could not be reached/)).toBeVisible();
    await a.page.getByRole('button', { name: 'Submit feedback' }).click();
    await expect(a.page.getByText('Success: your feedback was saved.')).toBeVisible();
    expect(await rowsWith(a.page, id, lost)).toHaveLength(1);
    await a.context.close();
  });

  test('entries that arrive while a sheet reloads all show once: no gap, no duplicate', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const b = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const view = await a.page.evaluate(() => location.hash.slice(1));
    const tag = unique('Burst');
    await b.page.goto(`/feedback/?id=${id}`);
    await expect(b.page.locator('body[data-sheet-ready="true"]')).toBeAttached({ timeout: SHEET_READY_MS });
    // Twelve entries from the other browser, sent while this one reloads the sheet twice.
    const burst = a.page.evaluate(
      async ([datasetId, label, v]) => {
        const send = (i: number) =>
          fetch(`/api/datasets/${datasetId}/feedback`, {
            method: 'POST',
            headers: { 'Content-Type': 'application/json', 'Idempotency-Key': `${label.replace(/[^A-Za-z0-9]/g, '')}-${i}-key` },
            body: JSON.stringify({
              name: 'Dr Burst',
              email: 'burst@example.org',
              phone: '',
              quality: 10 + i,
              feature: 20 + i,
              comments: `${label} #${i}`,
              view: v,
            }),
          }).then((r) => r.status);
        const statuses: number[] = [];
        for (let i = 0; i < 12; i++) {
          statuses.push(await send(i));
          await new Promise((r) => setTimeout(r, 60));
        }
        return statuses;
      },
      [id, tag, view] as const,
    );
    await b.page.reload();
    await b.page.waitForTimeout(200);
    await b.page.reload();
    expect(await burst).toEqual(Array(12).fill(201));
    const rows = b.page.locator('#sheet tbody tr', { hasText: tag });
    await expect(rows).toHaveCount(12, { timeout: LIVE_UPDATE_MS });
    const texts = await rows.locator('td:nth-child(6)').allTextContents();
    expect(new Set(texts).size).toBe(12);
    await a.context.close();
    await b.context.close();
  });

  test('field errors show at the field and nothing is saved', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const comment = unique('Bad email');
    await a.page.getByLabel('Email').fill('not an email');
    await submitFeedback(a.page, comment, '101');
    await expect(a.page.getByText('Not saved: 2 fields need attention.')).toBeVisible();
    await expect(a.page.locator('#fb-email-error')).toHaveText('Enter a valid email address.');
    await expect(a.page.getByLabel('Email')).toHaveAttribute('aria-invalid', 'true');
    await expect(a.page.locator('#fb-quality-error')).toHaveText('Quality rank must be at most 100.');
    // What was typed stays, so it can be corrected.
    await expect(a.page.getByLabel('Comments')).toHaveValue(comment);
    expect(await rowsWith(a.page, id, comment)).toHaveLength(0);
    await a.context.close();
  });

  test('a viewer sees no email or phone in the page, the API or the CSV, and gets no form', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const comment = unique('Private contact');
    await submitFeedback(a.page, comment);
    await expect(a.page.getByText('Success: your feedback was saved.')).toBeVisible();

    const v = await signedInContext(browser, VIEWER.username);
    await v.page.goto(`/feedback/?id=${id}`);
    await expect(v.page.locator('#sheet tbody tr', { hasText: comment })).toBeVisible();
    const html = await v.page.content();
    for (const secret of [CLINICIAN.email, CLINICIAN.phone]) expect(html).not.toContain(secret);
    await expect(v.page.locator('#sheet thead')).not.toContainText('Email');
    const api = await fetchText(v.page, `/api/datasets/${id}/feedback?limit=500`);
    expect(api).toContain(comment);
    for (const secret of [CLINICIAN.email, CLINICIAN.phone, '"email"', '"phone"']) expect(api).not.toContain(secret);
    const csv = await fetchText(v.page, `/api/datasets/${id}/feedback.csv`);
    expect(csv).toContain(comment);
    for (const secret of [CLINICIAN.email, CLINICIAN.phone]) expect(csv).not.toContain(secret);
    await openViewer(v.page, id);
    await expect(v.page.getByText('Your role lets you read feedback, not submit it.')).toBeVisible();
    await expect(v.page.getByRole('button', { name: 'Submit feedback' })).toBeHidden();
    await expect(v.page.locator('.feedback-panel .entries li', { hasText: comment })).toBeVisible();
    await a.context.close();
    await v.context.close();
  });

  test('an admin deletes an entry from the sheet; it leaves every open sheet', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const comment = unique('To be deleted');
    await submitFeedback(a.page, comment);
    await expect(a.page.getByText('Success: your feedback was saved.')).toBeVisible();
    await a.page.goto(`/feedback/?id=${id}`);
    await expect(a.page.locator('#sheet tbody tr', { hasText: comment })).toBeVisible();
    // Clinicians get no delete button.
    await expect(a.page.getByRole('button', { name: /^Delete/ })).toHaveCount(0);

    const adminContext = await browser.newContext();
    const admin = { context: adminContext, page: await adminContext.newPage() };
    await signInAdmin(admin.page);
    await admin.page.goto(`/feedback/?id=${id}`);
    const row = admin.page.locator('#sheet tbody tr', { hasText: comment });
    await row.getByRole('button', { name: /^Delete: the feedback of/ }).click();
    // Moderation says why: without a reason nothing goes.
    const dialog = admin.page.getByRole('dialog', { name: 'Delete this feedback' });
    await dialog.getByRole('button', { name: 'Delete the entry' }).click();
    await expect(dialog.getByRole('alert')).toHaveText('Say why, in a few words.');
    await expect(row).toHaveCount(1);
    await dialog.getByLabel('Reason for deleting').fill('A test entry, not a review.');
    await dialog.getByRole('button', { name: 'Delete the entry' }).click();
    await expect(admin.page.getByRole('status').filter({ hasText: 'Deleted the feedback of' })).toBeVisible();
    await expect(row).toHaveCount(0);
    // The clinician's open sheet sees it go without a reload.
    await expect(a.page.locator('#sheet tbody tr', { hasText: comment })).toHaveCount(0, { timeout: LIVE_UPDATE_MS });
    // The admin's message outlasts the sheet's next poll (a good poll clears only its own errors).
    await admin.page.waitForResponse((r) => r.url().includes('/feedback?after='));
    await expect(admin.page.getByRole('status').filter({ hasText: 'Deleted the feedback of' })).toBeVisible({ timeout: 1_000 });
    await a.context.close();
    await admin.context.close();
  });

  test('formula cells are neutralised in the CSV download', async ({ browser }) => {
    const a = await signedInContext(browser, CLINICIAN.username);
    const id = await phantomId(a.page);
    await openViewer(a.page, id);
    const formula = `=HYPERLINK("http://evil.example/${Date.now()}","click")`;
    await submitFeedback(a.page, formula);
    await expect(a.page.getByText('Success: your feedback was saved.')).toBeVisible();
    await a.page.goto(`/feedback/?id=${id}`);
    await expect(a.page.locator('body[data-sheet-ready="true"]')).toBeAttached({ timeout: SHEET_READY_MS });
    const download = a.page.waitForEvent('download');
    await a.page.getByRole('link', { name: 'Download CSV' }).click();
    const file = await download;
    expect(file.suggestedFilename()).toBe(`feedback-${id}.csv`);
    const { readFile } = await import('node:fs/promises');
    const text = await readFile((await file.path())!, 'utf8');
    expect(text).toContain(`"'${formula.replaceAll('"', '""')}"`);
    expect(text).not.toMatch(/(^|,)"[=+\-@]/m);
    await a.context.close();
  });
});
