// Guessing one account from many addresses: the /64 of an IPv6 client, the account-wide budget and
// the known-device cookie that keeps its owner in (auth/throttle.ts, auth/known-device.ts).
import { env } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';
import { ACCOUNT_WIDE_BUDGET } from '../../worker/src/auth/throttle';
import { deviceToken } from '../../worker/src/auth/known-device';
import { totpCode } from '../../worker/src/auth/totp';
import { addInvite, addUser, call, PASSWORD } from './helpers';

const WRONG = 'wrong password here';

function attempt(username: string, password: string, address: string, options: { device?: string; totp?: string } = {}) {
  return call('POST', '/api/session', {
    body: { username, password, ...(options.totp ? { totp: options.totp } : {}) },
    headers: { 'CF-Connecting-IP': address, ...(options.device ? { Cookie: options.device } : {}) },
  });
}

/** The known-device cookie a successful sign-in set, as the browser sends it back. */
function deviceCookie(response: Response): string {
  const set = response.headers.getSetCookie().find((c) => c.startsWith('__Host-tessera-device='));
  expect(set, 'a known-device cookie').toBeDefined();
  expect(set).toMatch(/HttpOnly/i);
  expect(set).toMatch(/Secure/i);
  expect(set).toMatch(/SameSite=Strict/i);
  return set!.split(';')[0]!;
}

/** How many of the answers had the password (or code) checked: every answer but a throttled one. */
const checked = (statuses: number[]) => statuses.filter((s) => s !== 429).length;
/** The free failures, plus one more for each wait (1, 2, 4 … s) that passed while they ran on a slow machine. */
const allowance = (free: number, started: number) => free + 1 + Math.ceil(Math.log2(1 + (Date.now() - started) / 1000));

/**
 * Wrong guesses (`guess(i)`, each from an address of its own) until a refusal says the wait is at
 * least `seconds`, and that wait: one that no pace of this machine ends before the next few
 * requests, so an answer after it does not depend on how long the guesses took (a wait of a
 * second or two can end meanwhile on a busy machine). Gives up after a minute.
 */
async function waitOfAtLeast(seconds: number, guess: (i: number) => Promise<Response>): Promise<number> {
  const started = Date.now();
  let wait = 0;
  for (let i = 0; wait < seconds && Date.now() - started < 60_000; i++) {
    const r = await guess(i);
    wait = r.status === 429 ? Number(r.headers.get('Retry-After')) : 0;
  }
  return wait;
}

describe('one account, many addresses', { timeout: 120_000 }, () => {
  it('counts the addresses of one IPv6 /64 as one: of 30 guesses from 30 of them, at most 6 are checked', async () => {
    const user = await addUser('viewer');
    const started = Date.now();
    const statuses: number[] = [];
    for (let i = 0; i < 30; i++) statuses.push((await attempt(user.username, WRONG, `2001:db8:7:9:${i.toString(16)}::1`)).status);
    expect(checked(statuses)).toBeLessThanOrEqual(allowance(5, started));
    // Another /64 is another client.
    expect((await attempt(user.username, PASSWORD, '2001:db8:7:a::1')).status).toBe(200);
  });

  it('holds the account to a budget of its own: of 150 guesses from 150 unrelated addresses, few are checked', async () => {
    const user = await addUser('clinician');
    const started = Date.now();
    const statuses: number[] = [];
    for (let i = 0; i < 150; i++) statuses.push((await attempt(user.username, WRONG, `198.18.${i}.${(i * 7) % 250}`)).status);
    expect(checked(statuses)).toBeLessThanOrEqual(allowance(ACCOUNT_WIDE_BUDGET.free, started));
    // A new browser waits too while the guessing goes on; the answer says how long.
    expect(await waitOfAtLeast(5, (i) => attempt(user.username, WRONG, `198.17.${i >> 8}.${i & 255}`))).toBeGreaterThanOrEqual(5);
    const fresh = await attempt(user.username, PASSWORD, '192.0.2.200');
    expect(fresh.status).toBe(429);
    expect(Number(fresh.headers.get('Retry-After'))).toBeGreaterThan(0);
  });

  it('never keeps the owner out of a browser where they signed in before, nor lets a cookie of another account or a forged one do so', async () => {
    const owner = await addUser('clinician');
    const other = await addUser('clinician');
    const device = deviceCookie(await attempt(owner.username, PASSWORD, '192.0.2.50'));
    const otherDevice = deviceCookie(await attempt(other.username, PASSWORD, '192.0.2.51'));
    for (let i = 0; i < 60; i++) await attempt(owner.username, WRONG, `198.19.${i}.1`);
    expect(await waitOfAtLeast(5, (i) => attempt(owner.username, WRONG, `198.16.${i >> 8}.${i & 255}`))).toBeGreaterThanOrEqual(5);
    expect((await attempt(owner.username, PASSWORD, '192.0.2.50', { device })).status).toBe(200);
    // The cookie exempts from the account-wide budget only: its own address still has its own.
    expect((await attempt(owner.username, PASSWORD, '192.0.2.52', { device: otherDevice })).status).toBe(429);
    const [name, exp] = device.split('=')[1]!.split('.');
    const forged = `__Host-tessera-device=${name}.${Number(exp) + 1000}.${'A'.repeat(43)}`;
    expect((await attempt(owner.username, PASSWORD, '192.0.2.53', { device: forged })).status).toBe(429);
    const signedElsewhere = `__Host-tessera-device=${await deviceToken('not the key', owner.username, Date.now() + 60_000)}`;
    expect((await attempt(owner.username, PASSWORD, '192.0.2.54', { device: signedElsewhere })).status).toBe(429);
  });

  it('counts wrong second factors the same way: an admin’s code guessed from many addresses', async () => {
    const secret = 'JBSWY3DPEHPK3PXPJBSWY3DPEHPK3PXP';
    const admin = await addUser('admin', { totpSecret: secret });
    const started = Date.now();
    const statuses: number[] = [];
    for (let i = 0; i < 60; i++) statuses.push((await attempt(admin.username, PASSWORD, `198.20.${i}.9`, { totp: '000000' })).status);
    expect(checked(statuses)).toBeLessThanOrEqual(allowance(ACCOUNT_WIDE_BUDGET.free, started));
    // The right code is sent while a wait of seconds is in force, not at the instant one ends.
    const wait = await waitOfAtLeast(5, (i) => attempt(admin.username, PASSWORD, `198.${21 + (i >> 8)}.${i & 255}.9`, { totp: '000000' }));
    expect(wait).toBeGreaterThanOrEqual(5);
    expect((await attempt(admin.username, PASSWORD, '198.20.200.9', { totp: totpCode(secret) })).status).toBe(429);
  });
});

describe('the invitation accept', () => {
  it('gives its address its claim back on success, as sign-in does, and keeps the failures counted', async () => {
    const address = '203.0.113.140';
    const accept = (code: string) =>
      call('POST', '/api/invites/accept', {
        body: { code, password: 'a passphrase I chose myself 2026' },
        headers: { 'CF-Connecting-IP': address },
      });
    for (let i = 0; i < 3; i++) expect((await accept(`0000-0000-0000-0000-0000-0000-0000-000${i}`)).status).toBe(400);
    const user = await addUser('clinician');
    expect((await accept(await addInvite(user, 'password'))).status).toBe(200);
    const row = await env.DB.prepare('SELECT failures, hour_failures FROM login_throttle WHERE username_key = ?')
      .bind(`addr:${address}`)
      .first<{ failures: number; hour_failures: number }>();
    expect(row).toEqual({ failures: 3, hour_failures: 3 });
  });
});
