import { readFileSync } from 'node:fs';
import AxeBuilder from '@axe-core/playwright';
import { expect, test, type Page } from '@playwright/test';
import { adminPage, PASSWORD, totpCode } from './session';

/** Serious or critical accessibility problems on the page as it is now (none is the bar). */
async function axeProblems(page: Page): Promise<string[]> {
  const results = await new AxeBuilder({ page }).analyze();
  return results.violations
    .filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${v.id}: ${v.nodes.map((n) => n.target.join(' ')).join(', ')}`);
}

const unique = (prefix: string) => `${prefix}-${Date.now().toString(36)}`;
const shownSecret = (page: Page) => page.getByLabel('The secret to pass on');
const status = (page: Page, text: string | RegExp) => page.locator('#admin-status').filter({ hasText: text });

/** Adds a user on the admin page and returns what is shown once (a one-time password or an invitation link). */
async function addUser(
  page: Page,
  username: string,
  role: string,
  delivery: 'A one-time password, shown here once' | 'An invitation link (valid 3 days)',
): Promise<string> {
  await page.getByText('Add a user').click();
  await page.getByLabel('New username').fill(username);
  await page.getByLabel('Role of the new user').selectOption(role);
  await page.getByLabel('Their name').fill(`Dr ${username}`);
  await page.getByLabel(delivery).check();
  await page.getByRole('button', { name: 'Add the user' }).click();
  await expect(status(page, `${username} is added as ${role}.`)).toBeVisible();
  await expect(shownSecret(page)).not.toBeEmpty();
  return (await shownSecret(page).textContent())!;
}

test.describe('the admin page', () => {
  test('a new admin made on the admin page signs in, chooses a password and sets up two-factor sign-in in the browser', async ({
    browser,
  }) => {
    const admin = await adminPage(browser);
    expect(await axeProblems(admin.page)).toEqual([]);
    const username = unique('e2e-new-admin');
    const oneTime = await addUser(admin.page, username, 'admin', 'A one-time password, shown here once');

    const context = await browser.newContext({ acceptDownloads: true });
    const page = await context.newPage();
    await page.goto('/');
    await page.getByLabel('Username').fill(username);
    await page.getByLabel('Password', { exact: true }).fill(oneTime);
    await page.getByRole('button', { name: 'Sign in' }).click();
    await page.getByLabel('One-time password').fill(oneTime);
    await page.getByLabel('New password', { exact: true }).fill('amber falcon 77 circles');
    await page.getByLabel('New password again').fill('amber falcon 77 circles');
    await page.getByRole('button', { name: 'Set my password' }).click();

    // A password alone sets up nothing: the second factor needs an enrolment code from another admin.
    await expect(page.getByRole('heading', { name: 'Set up two-factor sign-in' })).toBeVisible();
    await page.getByLabel('Enrolment code').fill('0000-0000-0000-0000-0000-0000-0000-0000');
    await page.getByRole('button', { name: 'Start set-up' }).click();
    await expect(page.getByRole('alert').filter({ hasText: 'not valid for your account' })).toBeVisible();
    await admin.page.getByRole('button', { name: `Make a second-factor enrolment code for ${username}` }).click();
    await expect(status(admin.page, `An enrolment code for ${username} is made.`)).toBeVisible();
    const code = (await shownSecret(admin.page).textContent())!;
    expect(code).toMatch(/^[0-9a-f]{4}(-[0-9a-f]{4}){7}$/);

    await page.getByLabel('Enrolment code').fill(code);
    await page.getByRole('button', { name: 'Start set-up' }).click();
    const qr = page.getByRole('img', { name: 'QR code of the authenticator set-up link' });
    await expect(qr).toBeVisible();
    expect(await axeProblems(page)).toEqual([]);
    // The QR code is drawn (dark modules on light), and the secret is there as text.
    const dark = await qr.evaluate((canvas: HTMLCanvasElement) => {
      const data = canvas.getContext('2d')!.getImageData(0, 0, canvas.width, canvas.height).data;
      let n = 0;
      for (let i = 0; i < data.length; i += 4) if (data[i]! < 64) n++;
      return n / (data.length / 4);
    });
    expect(dark).toBeGreaterThan(0.2);
    expect(dark).toBeLessThan(0.8);
    const secret = (await page.locator('#totp-secret').textContent())!.replaceAll(' ', '');
    expect(secret).toMatch(/^[A-Z2-7]{32}$/);
    await page.getByLabel('Code from the app').fill('000000');
    await page.getByRole('button', { name: 'Confirm the code' }).click();
    await expect(page.getByRole('alert').filter({ hasText: 'That code is not valid' })).toBeVisible();
    await page.getByLabel('Code from the app').fill(totpCode(secret));
    await page.getByRole('button', { name: 'Confirm the code' }).click();

    const codes = page.locator('#recovery-list li');
    await expect(codes).toHaveCount(10);
    const first = (await codes.first().textContent())!;
    const download = page.waitForEvent('download');
    await page.getByRole('button', { name: 'Download the recovery codes' }).click();
    const file = readFileSync((await (await download).path())!, 'utf8');
    expect(file).toContain(`Tessera recovery codes for ${username}`);
    expect(file).toContain(first);
    await page.getByRole('button', { name: 'I saved them: continue' }).click();
    await expect(page.getByRole('heading', { name: 'Your datasets' })).toBeVisible();
    await page.getByRole('link', { name: 'Admin' }).click();
    await expect(page.locator('body[data-admin-ready="true"]')).toBeAttached();

    // New recovery codes from the profile page, after a fresh code from the app (the last one is spent).
    await page.goto('/profile/');
    // This step's code was spent on the confirmation: the next step's (one step of drift is allowed), without waiting for it.
    await page.getByLabel('Code from the app').fill(totpCode(secret, 1));
    await page.getByRole('button', { name: 'Make new recovery codes' }).click();
    await expect(page.locator('#recovery-list li')).toHaveCount(10);
    await expect(page.locator('#recovery-list li').first()).not.toHaveText(first);
    await context.close();
    await admin.context.close();
  });

  test('users: an invitation link lets a new user choose a password; search, role, disable and enable, reset password, end sessions', async ({
    browser,
  }) => {
    const admin = await adminPage(browser);
    const page = admin.page;
    const username = unique('e2e-invited');
    const link = await addUser(page, username, 'clinician', 'An invitation link (valid 3 days)');
    expect(link).toMatch(/\/#invite=[0-9a-f-]{39}$/);

    const invited = await browser.newContext();
    const other = await invited.newPage();
    await other.goto(link);
    await expect(other.getByRole('heading', { name: 'Welcome: choose your password' })).toBeVisible();
    await other.getByLabel('Password for your account').fill('harbour lights 19 softly');
    await other.getByLabel('The same password again').fill('harbour lights 19 softly');
    await other.getByRole('button', { name: 'Create my password' }).click();
    await expect(other.getByRole('heading', { name: 'Your datasets' })).toBeVisible();
    await expect(other.getByText('No dataset has been shared with you yet.')).toBeVisible();
    // The code is gone from the address.
    expect(new URL(other.url()).hash).toBe('');

    await page.reload();
    await expect(page.locator('body[data-admin-ready="true"]')).toBeAttached();
    await page.getByLabel('Search users').fill(username);
    await expect(page.locator('#users-table tbody tr')).toHaveCount(1);
    await page.getByLabel(`Role of ${username}`).selectOption('viewer');
    await expect(status(page, `${username} is now viewer; their sessions ended.`)).toBeVisible();
    await other.reload();
    await expect(other.getByRole('heading', { name: 'Sign in' })).toBeVisible();

    await page.getByRole('button', { name: `Disable ${username}` }).click();
    await expect(status(page, `${username} is disabled.`)).toBeVisible();
    await expect(page.locator(`tr[data-user="${username}"]`)).toContainText('disabled');
    await page.getByRole('button', { name: `Enable ${username}` }).click();
    await expect(status(page, `${username} is enabled.`)).toBeVisible();

    await page.getByRole('button', { name: `Reset the password of ${username}` }).click();
    await expect(status(page, `The password of ${username} is reset.`)).toBeVisible();
    const oneTime = (await shownSecret(page).textContent())!;
    expect(oneTime.length).toBeGreaterThanOrEqual(16);
    await page.getByRole('button', { name: `End the sessions of ${username}` }).click();
    await expect(status(page, new RegExp(`^\\d+ sessions? of ${username} ended\\.$`))).toBeVisible();
    // An admin cannot lock themselves out.
    await page.getByLabel('Search users').fill('e2e-admin');
    await page.getByRole('button', { name: 'Disable e2e-admin', exact: true }).click();
    await expect(status(page, /^Not done: You cannot disable yourself/)).toBeVisible();
    await invited.close();
    await admin.context.close();
  });

  test('grants, datasets and the audit log: grant and revoke, edit, remove after typing the title, filter and export', async ({
    browser,
  }) => {
    const admin = await adminPage(browser);
    const page = admin.page;
    const rows = page.locator('#datasets-table tbody tr');
    const disposable = rows.filter({ has: page.getByRole('textbox', { name: /^Title of E2E disposable/ }) }).first();
    const title = await disposable.getByRole('textbox', { name: /^Title of/ }).inputValue();
    await expect(disposable).toContainText(/1 page, [\d.]+ (B|kB)/);

    const box = page.getByRole('checkbox', { name: `${title} for e2e-profile-2` });
    await box.check();
    await expect(status(page, `e2e-profile-2 may now open ${title}.`)).toBeVisible();
    await page.reload();
    await expect(page.locator('body[data-admin-ready="true"]')).toBeAttached();
    await expect(box).toBeChecked();
    await box.uncheck();
    await expect(status(page, `e2e-profile-2 may no longer open ${title}.`)).toBeVisible();

    const edited = `${title} (edited)`;
    await page.getByRole('textbox', { name: `Title of ${title}` }).fill(edited);
    await page.getByRole('textbox', { name: `Description of ${title}` }).fill('Edited on the admin page.');
    await page.getByRole('button', { name: `Save ${title}` }).click();
    await expect(status(page, `${edited} is saved.`)).toBeVisible();
    await page.getByRole('button', { name: `Remove ${edited}` }).click();
    const dialog = page.getByRole('dialog', { name: 'Remove this dataset' });
    await dialog.getByLabel('Title of the dataset to remove').fill(title);
    await dialog.getByRole('button', { name: 'Remove the dataset' }).click();
    await expect(dialog.getByRole('alert')).toHaveText('Type the title exactly as it is written.');
    await dialog.getByLabel('Title of the dataset to remove').fill(edited);
    await dialog.getByRole('button', { name: 'Remove the dataset' }).click();
    await expect(status(page, `${edited} is removed.`)).toBeVisible();
    await expect(page.getByRole('textbox', { name: `Title of ${edited}` })).toHaveCount(0);

    await page.getByLabel('Action', { exact: true }).fill('dataset.remove');
    await page.getByLabel('Actor', { exact: true }).fill('e2e-admin');
    await page.getByRole('button', { name: 'Show entries' }).click();
    const entry = page.locator('#audit-table tbody tr').filter({ hasText: edited });
    await expect(entry).toHaveCount(1);
    await expect(entry).toContainText('e2e-admin');
    await expect(page.getByRole('button', { name: 'Newer entries' })).toBeDisabled();
    const download = page.waitForEvent('download');
    await page.getByRole('link', { name: 'Download these entries (CSV)' }).click();
    const csv = readFileSync((await (await download).path())!, 'utf8');
    expect(csv.split('\r\n')[0]).toContain('"seq","time (UTC)","actor","action","target","outcome","detail"');
    expect(csv).toContain('dataset.remove');
    expect(csv).not.toContain('grant.add');
    expect(await axeProblems(page)).toEqual([]);
    await admin.context.close();
  });

  test('patient groups: two datasets linked with the admin’s labels and dates, in date order; a wrong one refused; unlinked', async ({
    browser,
  }) => {
    const admin = await adminPage(browser);
    const page = admin.page;
    const member = (n: number, what: 'Dataset' | 'Label' | 'Study date' = 'Dataset') =>
      page.getByLabel(`${what} of member ${n}`, { exact: true });
    // Datasets no other test links or removes (the e2e server links the CT phantom with the segmented one).
    const [first, second] = ['E2E group A', 'E2E group B'];
    const groups = page.locator('#groups-table tbody tr');
    await expect(groups.filter({ hasText: 'CT prior (2024-11-02): E2E segmented phantom' })).toHaveCount(1);
    // A try before this one may have left them linked.
    const left = page.getByRole('button', { name: 'Unlink the group of CT 2024-11, CT 2025-03' });
    if (await left.isVisible()) await left.click();
    await expect(groups.filter({ hasText: first })).toHaveCount(0);
    // A row left without a date is refused with the contract's words, and nothing is linked.
    await member(1).selectOption({ label: first });
    await member(1, 'Label').fill('CT 2025-03');
    await member(1, 'Study date').fill('2025-03-14');
    await member(2).selectOption({ label: second });
    await member(2, 'Label').fill('CT 2024-11');
    await page.getByRole('button', { name: 'Link as one patient' }).click();
    await expect(status(page, /^Not done: .*YYYY-MM-DD/)).toBeVisible();
    await expect(groups.filter({ hasText: first })).toHaveCount(0);
    await member(2, 'Study date').fill('2024-11-02');
    await page.getByRole('button', { name: 'Link as one patient' }).click();
    await expect(status(page, 'Linked as one patient: CT 2025-03, CT 2024-11.')).toBeVisible();
    // Oldest study first, whatever order they were given in.
    await expect(groups.filter({ hasText: first })).toHaveText(
      new RegExp(`^CT 2024-11 \\(2024-11-02\\): ${second} · CT 2025-03 \\(2025-03-14\\): ${first}`),
    );
    // A dataset already linked cannot join another group.
    await page.getByRole('button', { name: 'Add a member' }).click();
    await expect(member(3)).toBeVisible();
    await member(1).selectOption({ label: 'E2E CT phantom' });
    await member(1, 'Label').fill('A');
    await member(1, 'Study date').fill('2020-01-01');
    await member(2).selectOption({ label: first });
    await member(2, 'Label').fill('B');
    await member(2, 'Study date').fill('2021-01-01');
    await page.getByRole('button', { name: 'Link as one patient' }).click();
    await expect(status(page, 'Not done: “E2E CT phantom” is already in another patient group.')).toBeVisible();
    expect(await axeProblems(page)).toEqual([]);
    await page.getByRole('button', { name: 'Unlink the group of CT 2024-11, CT 2025-03' }).click();
    await expect(status(page, 'The datasets are no longer linked.')).toBeVisible();
    await expect(groups.filter({ hasText: first })).toHaveCount(0);
    await admin.context.close();
  });
});

test.describe('the profile page', () => {
  test('changes one’s details and password, and signs out everywhere else', async ({ browser }) => {
    const contexts = [await browser.newContext(), await browser.newContext()];
    const [here, there] = await Promise.all(contexts.map((c) => c.newPage()));
    // One of the seeded profile accounts that still has the test password (each try may change one);
    // a retry starts with the other, so the sessions a failed try left on the first do not count.
    let username = '';
    for (const n of test.info().retry ? [2, 1] : [1, 2]) {
      for (const page of [here!, there!]) {
        await page.goto('/');
        await page.getByLabel('Username').fill(`e2e-profile-${n}`);
        await page.getByLabel('Password', { exact: true }).fill(PASSWORD);
        await page.getByRole('button', { name: 'Sign in' }).click();
      }
      const inside = here!.getByRole('heading', { name: 'Your datasets' });
      await expect(inside.or(here!.getByText('Wrong username or password.'))).toBeVisible();
      if (await inside.isVisible()) {
        username = `e2e-profile-${n}`;
        break;
      }
    }
    expect(username).not.toBe('');
    await here!.getByRole('link', { name: 'Your profile' }).click();
    await expect(here!.getByRole('heading', { name: 'Your profile' })).toBeVisible();
    await expect(here!.locator('#sessions tbody tr')).toHaveCount(2);
    expect(await axeProblems(here!)).toEqual([]);

    await here!.getByLabel('Phone').fill('+41 21 555 12 34');
    await here!.getByRole('button', { name: 'Save my details' }).click();
    await expect(here!.getByRole('status').filter({ hasText: 'Your details are saved.' })).toBeVisible();
    await here!.getByLabel('Email').fill('not an email');
    await here!.getByRole('button', { name: 'Save my details' }).click();
    await expect(here!.locator('#details-error')).not.toBeEmpty();
    await here!.reload();
    await expect(here!.getByLabel('Phone')).toHaveValue('+41 21 555 12 34');

    await here!.getByRole('button', { name: 'Sign out everywhere else' }).click();
    await expect(here!.getByRole('status').filter({ hasText: 'Signed out everywhere else (1 session ended).' })).toBeVisible();
    await there!.reload();
    await expect(there!.getByRole('heading', { name: 'Sign in' })).toBeVisible();

    await here!.getByLabel('Current password').fill('not my password at all');
    await here!.getByLabel('New password', { exact: true }).fill('copper meadow 31 gently');
    await here!.getByLabel('New password again').fill('copper meadow 31 gently');
    await here!.getByRole('button', { name: 'Change my password' }).click();
    await expect(here!.locator('#password-error')).toHaveText('This is not your current password.');
    await here!.getByLabel('Current password').fill(PASSWORD);
    await here!.getByRole('button', { name: 'Change my password' }).click();
    await expect(here!.getByRole('status').filter({ hasText: 'Your password is changed' })).toBeVisible();
    await expect(here!.locator('#sessions tbody tr')).toHaveCount(1);
    for (const c of contexts) await c.close();
  });
});
