import { expect, test, type Page } from '@playwright/test';
import { adminPage, CLINICIAN, openViewer, signedInContext, thumbnailOutage } from './session';

// The e2e server's PACS: Orthanc holding the MR sample, behind nginx (CORS for this origin, a bearer token).
const PACS = `http://127.0.0.1:${process.env['E2E_PACS_PORT']}`;
const TOKEN = process.env['E2E_PACS_TOKEN']!;
/** What identifies the sample's patient and study: none of it may reach Tessera. */
const IDENTIFIERS = ['123565', '20010316', '0.0.0.0.2.8811.20010413115754.12432', '0.0.0.0.3.8811.2.20010413115754.12432'];

async function connect(page: Page, token: string): Promise<void> {
  await page.getByLabel('DICOMweb URL').fill(`${PACS}/dicom-web`);
  await page.getByLabel('PACS authentication').selectOption('bearer');
  await page.getByLabel('PACS token').fill(token);
}

/** Connects with the right token, finds the sample's study (or its dual-echo copy's) by patient ID, and imports its series under `title`. */
async function importSeries(page: Page, title: string, patient = '123565'): Promise<void> {
  await connect(page, TOKEN);
  await page.getByLabel('Patient ID').fill(patient);
  await page.getByRole('button', { name: 'Search the PACS' }).click();
  await expect(page.locator('#pacs-status')).toHaveText('1 study found.');
  await page
    .getByRole('table', { name: 'Studies found' })
    .getByRole('button', { name: /^Series of / })
    .click();
  await expect(page.locator('#pacs-status')).toHaveText('1 series in the study.');
  await page.getByLabel('Title of the imported study').fill(title);
  await page
    .getByRole('table', { name: 'Series of the study' })
    .getByRole('button', { name: /^Import series / })
    .click();
}

test.describe('importing from a PACS on the admin page', () => {
  test('an admin searches the PACS, imports a series (resumed after a failed try and a reload), a granted clinician opens it; nothing that identifies the patient reaches Tessera', async ({
    browser,
    baseURL,
  }) => {
    const admin = await adminPage(browser);
    const page = admin.page;
    const status = page.locator('#pacs-status');
    const toTessera: string[] = [];
    const puts: string[] = [];
    page.on('request', (r) => {
      if (!r.url().startsWith(baseURL!)) return;
      toTessera.push(`${r.method()} ${r.url()} ${r.postDataBuffer()?.toString('latin1') ?? ''}`);
      if (r.method() === 'PUT') puts.push(new URL(r.url()).pathname.split('/').pop()!);
    });
    await expect(page.locator('#pacs-origins')).toHaveText(PACS);

    // An origin the deployment does not allow: the page refuses it, and so does the browser's CSP.
    const other = PACS.replace('127.0.0.1', 'localhost');
    await page.getByLabel('DICOMweb URL').fill(`${other}/dicom-web`);
    await page.getByRole('button', { name: 'Search the PACS' }).click();
    await expect(status).toContainText(`${other} is not a PACS this deployment allows (${PACS})`);
    const csp = await page.evaluate(async (url) => {
      const violated = new Promise<string>((resolve) =>
        document.addEventListener('securitypolicyviolation', (e) => resolve(e.effectiveDirective), { once: true }),
      );
      const outcome = await fetch(url).then(
        () => 'fetched',
        () => 'refused',
      );
      return { outcome, directive: await Promise.race([violated, new Promise<string>((r) => setTimeout(() => r('none'), 5000))]) };
    }, `${other}/dicom-web/studies`);
    expect(csp).toEqual({ outcome: 'refused', directive: 'connect-src' });

    // A wrong token: the proxy's 401, in plain words.
    await connect(page, 'not-the-token');
    await page.getByRole('button', { name: 'Search the PACS' }).click();
    await expect(status).toContainText('refused the credentials (401)');

    // First try: the thumbnail never gets through, so the import stops short of a dataset.
    const outage = await thumbnailOutage(page);
    const title = `E2E imported MR ${Date.now().toString(36)}`;
    await importSeries(page, title);
    await expect(status).toHaveText('Not imported: thumbnail.png: Service unavailable.', { timeout: 120_000 });

    // After a reload (the credentials are gone with the tab's memory), the same import again: only what is missing is sent.
    outage.restore();
    await page.reload();
    await expect(page.locator('body[data-admin-ready="true"]')).toBeAttached();
    await expect(page.getByLabel('PACS token')).toHaveValue('');
    puts.length = 0;
    await importSeries(page, title);
    await expect(status).toHaveText(new RegExp(`^${title} is imported \\(\\d+ files\\)`), { timeout: 120_000 });
    expect(puts).toEqual(['thumbnail.png']);
    const id = await page.locator('body').getAttribute('data-uploaded');

    await page.getByRole('checkbox', { name: `${title} for ${CLINICIAN.username}` }).check();
    await expect(page.locator('#admin-status')).toHaveText(`${CLINICIAN.username} may now open ${title}.`);
    const clinician = await signedInContext(browser, CLINICIAN.username);
    await openViewer(clinician.page, id!);
    await expect(clinician.page.getByRole('heading', { level: 1 })).toHaveText(title);
    await expect(clinician.page.locator('body')).toHaveAttribute('data-volume-dims', '256×256×20');
    await clinician.context.close();

    for (const identifier of IDENTIFIERS)
      expect(
        toTessera.filter((r) => r.includes(identifier)),
        identifier,
      ).toEqual([]);
    expect(toTessera.some((r) => r.includes(TOKEN))).toBe(false);
    await admin.context.close();
  });

  test('a series of two echoes asks which stack to import, and imports the one chosen', async ({ browser }) => {
    const admin = await adminPage(browser);
    const page = admin.page;
    const status = page.locator('#pacs-status');
    const manifests: string[] = [];
    const retrievals: string[] = [];
    page.on('request', (r) => {
      if (r.method() === 'POST' && new URL(r.url()).pathname === '/api/admin/uploads')
        manifests.push(r.postDataBuffer()?.toString('utf8') ?? '');
      if (r.method() === 'GET' && r.url().startsWith(PACS) && /\/series\/[^/]+\/instances\/[^/]+$/.test(new URL(r.url()).pathname))
        retrievals.push(r.url());
    });
    // The e2e PACS's copy of the sample as a dual-echo series (scripts/lib/dual-echo.ts): echo 2 is echo 1 raised by 3000.
    const title = `E2E dual echo ${Date.now().toString(36)}`;
    await importSeries(page, title, '654321');
    await expect(status).toHaveText('The series holds 2 stacks (echoes, time points or localisers): choose one, then import again.', {
      timeout: 120_000,
    });
    expect(manifests).toEqual([]);
    // The 40 instances are retrieved once; importing the stack chosen reuses them.
    expect(retrievals.length).toBe(40);
    await page.getByLabel('Stack to import').selectOption({ label: '2. MR FSE PD AXIAL OBL (echo 2): 256×256, 20 slices' });
    await page
      .getByRole('table', { name: 'Series of the study' })
      .getByRole('button', { name: /^Import series / })
      .click();
    await expect(status).toHaveText(new RegExp(`^${title} is imported \\(\\d+ files\\)`), { timeout: 120_000 });
    expect(manifests.length).toBe(1);
    expect(retrievals.length).toBe(40);
    expect((JSON.parse(manifests[0]!) as { manifest: { histogram: { min: number } } }).manifest.histogram.min).toBe(3000);
    await expect(page.getByLabel('Stack to import')).toBeHidden();
    await admin.context.close();
  });
});
