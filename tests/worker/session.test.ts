import { env } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';
import { MAX_PBKDF2_ITERATIONS, PBKDF2_ITERATIONS, hashPassword, verifyPassword } from '../../worker/src/auth/password';
import { IDLE_TIMEOUT_MS, ABSOLUTE_TIMEOUT_MS } from '../../worker/src/auth/sessions';
import { IDLE_HEADER } from '../../contracts/idle';
import { hashOneTimeCode, totpCode } from '../../worker/src/auth/totp';
import { scheduled } from '../../worker/src/index';
import { PASSWORD, addInvite, addUser, call, heldCall, sessionCookie, signIn, type TestUser } from './helpers';

const sha256 = async (text: string) =>
  Array.from(new Uint8Array(await crypto.subtle.digest('SHA-256', new TextEncoder().encode(text))), (b) =>
    b.toString(16).padStart(2, '0'),
  ).join('');

describe('passwords', () => {
  it('stay at or under the 100,000 PBKDF2 iterations production allows', async () => {
    expect(PBKDF2_ITERATIONS).toBeLessThanOrEqual(100_000);
    expect(MAX_PBKDF2_ITERATIONS).toBe(100_000);
    const [, iterations] = (await hashPassword('x'.repeat(12), env.PASSWORD_PEPPER)).split('$');
    expect(Number(iterations)).toBeLessThanOrEqual(100_000);
    await expect(hashPassword('x'.repeat(12), env.PASSWORD_PEPPER, 100_001)).rejects.toThrow(/cap/);
  });

  it('verify a hash made by the Node admin CLI', async () => {
    expect(await verifyPassword(env.NODE_PASSWORD, env.NODE_HASH, env.PASSWORD_PEPPER)).toBe(true);
    expect(await verifyPassword(`${env.NODE_PASSWORD}!`, env.NODE_HASH, env.PASSWORD_PEPPER)).toBe(false);
    expect(await verifyPassword(env.NODE_PASSWORD, env.NODE_HASH, 'another pepper')).toBe(false);
  });
});

describe('sign-in', () => {
  it('sets a __Host- cookie with the strict attributes, stores only the token hash and returns the user', async () => {
    const user = await addUser('clinician');
    const { response, cookie } = await signIn(user.username);
    expect(response.status).toBe(200);
    const setCookie = response.headers.getSetCookie().find((c) => c.startsWith('__Host-tessera='))!;
    expect(setCookie).toMatch(/^__Host-tessera=[A-Za-z0-9_-]{43};/);
    for (const attribute of ['HttpOnly', 'Secure', 'SameSite=Strict', 'Path=/']) expect(setCookie).toContain(attribute);
    const token = cookie!.split('=')[1]!;
    const stored = await env.DB.prepare('SELECT token_hash FROM sessions WHERE user_id = ?').bind(user.id).first<{ token_hash: string }>();
    expect(stored!.token_hash).toBe(await sha256(token));
    const body = await response.json<{ user: Record<string, unknown> }>();
    expect(body.user).toMatchObject({ username: user.username, role: 'clinician' });
    expect(JSON.stringify(body)).not.toMatch(/pbkdf2|password_hash|totp_secret/);
  });

  it('answers an unknown user and a wrong password identically', async () => {
    const user = await addUser('viewer');
    const wrong = await call('POST', '/api/session', { body: { username: user.username, password: 'not the password at all' } });
    const unknown = await call('POST', '/api/session', { body: { username: 'nobody-here', password: 'not the password at all' } });
    expect(wrong.status).toBe(401);
    expect(unknown.status).toBe(401);
    expect(await wrong.text()).toBe(await unknown.text());
    expect(wrong.headers.get('Set-Cookie')).toBeNull();
  });

  it('refuses a disabled user with the same answer', async () => {
    const user = await addUser('viewer', { disabled: true });
    const response = await call('POST', '/api/session', { body: { username: user.username, password: PASSWORD } });
    expect(response.status).toBe(401);
    expect(await response.json()).toEqual({ error: { code: 'invalid_credentials', message: 'Wrong username or password.' } });
  });

  it('issues a new token at every sign-in and ends the one the browser carried (no fixation)', async () => {
    const user = await addUser('viewer');
    const first = await signIn(user.username);
    const second = await call('POST', '/api/session', { cookie: first.cookie!, body: { username: user.username, password: PASSWORD } });
    const cookie = /^(__Host-tessera=[^;]*)/.exec(second.headers.get('Set-Cookie')!)![1]!;
    expect(cookie).not.toBe(first.cookie);
    expect((await call('GET', '/api/session', { cookie: first.cookie! })).status).toBe(401);
    expect((await call('GET', '/api/session', { cookie })).status).toBe(200);
  });

  it('ignores a session token an attacker planted', async () => {
    const planted = '__Host-tessera=AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA';
    expect((await call('GET', '/api/session', { cookie: planted })).status).toBe(401);
  });

  it('throttles after 5 failures with growing delays, for known and unknown names alike', async () => {
    const user = await addUser('viewer');
    for (const name of [user.username, 'ghost-user']) {
      for (let i = 0; i < 5; i++)
        expect((await call('POST', '/api/session', { body: { username: name, password: 'wrong password here' } })).status).toBe(401);
      const sixth = await call('POST', '/api/session', { body: { username: name, password: 'wrong password here' } });
      expect(sixth.status).toBe(401);
      const blocked = await call('POST', '/api/session', { body: { username: name, password: PASSWORD } });
      expect(blocked.status).toBe(429);
      expect(Number(blocked.headers.get('Retry-After'))).toBeGreaterThanOrEqual(1);
    }
    const row = await env.DB.prepare('SELECT failures, locked_until, last_failure_at FROM login_throttle WHERE username_key = ?')
      .bind(`acct:${user.username.toLowerCase()}|unknown`)
      .first<{ failures: number; locked_until: number; last_failure_at: number }>();
    // Six checked attempts; the seventh was refused without being counted.
    expect(row!.failures).toBe(6);
    expect(row!.locked_until - row!.last_failure_at).toBe(1000);
  });

  it('caps failures at 100 an hour', async () => {
    const now = Date.now();
    await env.DB.prepare(
      "INSERT INTO login_throttle (username_key, failures, window_start, hour_failures, last_failure_at, locked_until) VALUES ('acct:hammered|unknown', 0, ?, 100, ?, 0)",
    )
      .bind(now - 1000, now - 1000)
      .run();
    const response = await call('POST', '/api/session', { body: { username: 'hammered', password: 'whatever it is' } });
    expect(response.status).toBe(429);
    expect(Number(response.headers.get('Retry-After'))).toBeGreaterThan(3500);
  });
});

// Each attempt hashes a password (PBKDF2, slow on purpose) and these tests make dozens: bounded
// generously, not by the default 5 s, so a busy machine does not fail them.
describe('throttling (the security review)', { timeout: 120_000 }, () => {
  const from = (address: string) => ({ 'CF-Connecting-IP': address });
  const attempt = (username: string, password: string, address: string) =>
    call('POST', '/api/session', { body: { username, password }, headers: from(address) });

  it('counts parallel guesses one by one: of 60 wrong passwords sent at once, at most 6 are checked', async () => {
    const user = await addUser('viewer');
    const started = Date.now();
    const answers = await Promise.all(Array.from({ length: 60 }, () => attempt(user.username, 'wrong password here', '203.0.113.5')));
    const seconds = (Date.now() - started) / 1000;
    const statuses = answers.map((r) => r.status);
    // Six, plus one more for each wait (1, 2, 4 … s) that passed while they ran on a slow machine.
    const allowed = 6 + Math.ceil(Math.log2(1 + seconds));
    expect(statuses.filter((s) => s === 401).length).toBeLessThanOrEqual(allowed);
    expect(statuses.filter((s) => s === 429).length).toBeGreaterThanOrEqual(60 - allowed);
    expect((await attempt(user.username, PASSWORD, '203.0.113.5')).status).toBe(429);
  });

  it('an outsider failing from another address cannot lock the user out', async () => {
    const user = await addUser('clinician');
    for (let i = 0; i < 12; i++) await attempt(user.username, 'wrong password here', '198.51.100.66');
    expect((await attempt(user.username, PASSWORD, '198.51.100.66')).status).toBe(429);
    expect((await attempt(user.username, PASSWORD, '192.0.2.10')).status).toBe(200);
  });

  it('one address trying many names is throttled after 20 failures, whatever the names', async () => {
    // Twenty free failures, the 21st checked and sets the wait, the 22nd waits.
    for (let i = 0; i < 21; i++) expect((await attempt(`spray-${i}`, 'wrong password here', '203.0.113.77')).status).toBe(401);
    const next = await attempt('spray-new-name', 'wrong password here', '203.0.113.77');
    expect(next.status).toBe(429);
    // Successes from a shared address (a hospital's NAT) do not use its budget.
    const user = await addUser('viewer');
    for (let i = 0; i < 25; i++) expect((await attempt(user.username, PASSWORD, '203.0.113.78')).status).toBe(200);
  });

  it('writes one audit row when throttling starts and one with the count when it ends, not one per attempt', async () => {
    const user = await addUser('viewer');
    const address = '203.0.113.90';
    for (let i = 0; i < 6; i++) await attempt(user.username, 'wrong password here', address);
    // A long wait, so no attempt below gets through on a slow machine.
    const key = `acct:${user.username.toLowerCase()}|${address}`;
    await env.DB.prepare('UPDATE login_throttle SET locked_until = ? WHERE username_key = ?')
      .bind(Date.now() + 600_000, key)
      .run();
    for (let i = 0; i < 30; i++) expect((await attempt(user.username, 'wrong password here', address)).status).toBe(429);
    const throttled = () =>
      env.DB.prepare(
        "SELECT detail FROM audit_log WHERE action = 'session.signin' AND target = ? AND json_extract(detail, '$.reason') = 'throttled' ORDER BY seq",
      )
        .bind(user.username.toLowerCase())
        .all<{ detail: string }>();
    expect((await throttled()).results).toHaveLength(1);
    // The wait is over: the next attempt is checked, and the 30 refusals are reported in one row.
    await env.DB.prepare('UPDATE login_throttle SET locked_until = 0 WHERE username_key = ?').bind(key).run();
    expect((await attempt(user.username, PASSWORD, address)).status).toBe(200);
    const rows = (await throttled()).results;
    expect(rows).toHaveLength(2);
    expect(JSON.parse(rows[1]!.detail)).toEqual({ reason: 'throttled', attempts: 30 });
  });

  it('throttles password changes on the account: parallel wrong current passwords are checked one by one', async () => {
    const user = await addUser('clinician');
    const cookie = await sessionCookie(user);
    const answers = await Promise.all(
      Array.from({ length: 30 }, () =>
        call('POST', '/api/session/password', { cookie, body: { current: 'not my password at all', next: 'a brand new passphrase 42' } }),
      ),
    );
    const statuses = answers.map((r) => r.status);
    expect(statuses.filter((s) => s === 400).length).toBeLessThanOrEqual(6);
    expect(statuses.filter((s) => s === 429).length).toBeGreaterThanOrEqual(24);
  });

  it('a refused request logs at most 200 characters of the path it named', async () => {
    const user = await addUser('clinician');
    const cookie = await sessionCookie(user);
    const long = `/api/admin/users/${'x'.repeat(5000)}/sessions`;
    expect((await call('DELETE', long, { cookie })).status).toBe(403);
    const row = await env.DB.prepare("SELECT target FROM audit_log WHERE actor_id = ? AND action = 'access.denied' ORDER BY seq DESC")
      .bind(user.id)
      .first<{ target: string }>();
    expect(row!.target.length).toBeLessThanOrEqual(200);
    expect(row!.target).toMatch(/^DELETE \/api\/admin\/users\/x+$/);
  });

  it('the hourly housekeeping removes day-old throttle rows and ended sessions', async () => {
    const now = Date.now();
    const day = 24 * 60 * 60 * 1000;
    await env.DB.prepare(
      "INSERT INTO login_throttle (username_key, failures, window_start, hour_failures, last_failure_at, locked_until) VALUES ('acct:old|x', 3, ?, 3, ?, 0), ('acct:recent|x', 3, ?, 3, ?, 0)",
    )
      .bind(now - 2 * day, now - 2 * day, now - 1000, now - 1000)
      .run();
    const user = await addUser('viewer');
    await sessionCookie(user);
    await env.DB.prepare('UPDATE sessions SET expires_at = ? WHERE user_id = ?')
      .bind(now - 1, user.id)
      .run();
    await scheduled({} as ScheduledController, env);
    const keys = (
      await env.DB.prepare("SELECT username_key FROM login_throttle WHERE username_key LIKE 'acct:%|x'").all<{ username_key: string }>()
    ).results.map((r) => r.username_key);
    expect(keys).toEqual(['acct:recent|x']);
    expect(await env.DB.prepare('SELECT count(*) AS n FROM sessions WHERE user_id = ?').bind(user.id).first('n')).toBe(0);
  });
});

describe('sessions', () => {
  it('expire after 30 idle minutes', async () => {
    const user = await addUser('viewer');
    const cookie = await sessionCookie(user);
    await env.DB.prepare('UPDATE sessions SET last_seen_at = ? WHERE user_id = ?')
      .bind(Date.now() - IDLE_TIMEOUT_MS - 1, user.id)
      .run();
    expect((await call('GET', '/api/session', { cookie })).status).toBe(401);
    expect(await env.DB.prepare('SELECT count(*) AS n FROM sessions WHERE user_id = ?').bind(user.id).first('n')).toBe(0);
  });

  it('idle out under a page’s background reads: only the person’s activity moves the timer', async () => {
    const user = await addUser('viewer');
    const cookie = await sessionCookie(user);
    const lastSeen = () =>
      env.DB.prepare('SELECT last_seen_at FROM sessions WHERE user_id = ?').bind(user.id).first<number>('last_seen_at');
    const away = Date.now() - 20 * 60_000;
    await env.DB.prepare('UPDATE sessions SET last_seen_at = ? WHERE user_id = ?').bind(away, user.id).run();
    // A poll from a page whose person left 20 minutes ago moves nothing, however often it comes.
    for (let i = 0; i < 3; i++)
      expect((await call('GET', '/api/session', { cookie, headers: { [IDLE_HEADER]: '1200' } })).status).toBe(200);
    expect(await lastSeen()).toBe(away);
    // The person came back 5 minutes ago: the timer moves to then, not to now.
    const before = Date.now();
    expect((await call('GET', '/api/session', { cookie, headers: { [IDLE_HEADER]: '300' } })).status).toBe(200);
    expect(await lastSeen()).toBeGreaterThanOrEqual(before - 300_000);
    expect(await lastSeen()).toBeLessThanOrEqual(Date.now() - 300_000);
    // Polls alone past the 30 minutes: the session is over.
    await env.DB.prepare('UPDATE sessions SET last_seen_at = ? WHERE user_id = ?')
      .bind(Date.now() - IDLE_TIMEOUT_MS + 1000, user.id)
      .run();
    expect((await call('GET', '/api/session', { cookie, headers: { [IDLE_HEADER]: '1800' } })).status).toBe(200);
    await env.DB.prepare('UPDATE sessions SET last_seen_at = last_seen_at - 2000 WHERE user_id = ?').bind(user.id).run();
    expect((await call('GET', '/api/session', { cookie, headers: { [IDLE_HEADER]: '0' } })).status).toBe(401);
  });

  it('expire 12 hours after sign-in however active', async () => {
    const user = await addUser('viewer');
    const cookie = await sessionCookie(user);
    await env.DB.prepare('UPDATE sessions SET expires_at = ?, created_at = ? WHERE user_id = ?')
      .bind(Date.now() - 1, Date.now() - ABSOLUTE_TIMEOUT_MS, user.id)
      .run();
    expect((await call('GET', '/api/session', { cookie })).status).toBe(401);
  });

  it('end at sign-out', async () => {
    const user = await addUser('viewer');
    const cookie = await sessionCookie(user);
    const out = await call('DELETE', '/api/session', { cookie });
    expect(out.status).toBe(200);
    expect(out.headers.get('Set-Cookie')).toMatch(/__Host-tessera=;.*Max-Age=0/);
    expect((await call('GET', '/api/session', { cookie })).status).toBe(401);
  });

  it('all end when an admin disables the user or changes the role', async () => {
    const admin = await addUser('admin');
    const adminCookie = await sessionCookie(admin);
    for (const change of [{ disabled: true }, { role: 'viewer' }]) {
      const user = await addUser('clinician');
      const cookies = [await sessionCookie(user), await sessionCookie(user)];
      expect((await call('PATCH', `/api/admin/users/${user.id}`, { cookie: adminCookie, body: change })).status).toBe(200);
      for (const cookie of cookies) expect((await call('GET', '/api/session', { cookie })).status).toBe(401);
    }
  });

  it('all end at a password change, and the changing browser gets a fresh one', async () => {
    const user = await addUser('clinician');
    const other = await sessionCookie(user);
    const mine = await sessionCookie(user);
    const response = await call('POST', '/api/session/password', {
      cookie: mine,
      body: { current: PASSWORD, next: 'a brand new long passphrase' },
    });
    expect(response.status).toBe(200);
    const fresh = /^(__Host-tessera=[^;]*)/.exec(response.headers.get('Set-Cookie')!)![1]!;
    expect((await call('GET', '/api/session', { cookie: other })).status).toBe(401);
    expect((await call('GET', '/api/session', { cookie: mine })).status).toBe(401);
    expect((await call('GET', '/api/session', { cookie: fresh })).status).toBe(200);
    expect((await signIn(user.username, 'a brand new long passphrase')).response.status).toBe(200);
  });

  it('refuse weak, common and username-based new passwords at the field', async () => {
    const user = await addUser('clinician', { username: 'zorblatt' });
    const cookie = await sessionCookie(user);
    for (const [next, message] of [
      ['short', /at least 12/],
      ['x'.repeat(129), /at most 128/],
      ['password1234', /too common/],
      ['zorblatt-rocks-4ever', /username/],
    ] as const) {
      const response = await call('POST', '/api/session/password', { cookie, body: { current: PASSWORD, next } });
      expect(response.status).toBe(400);
      expect((await response.json<{ error: { fields: { next: string } } }>()).error.fields.next).toMatch(message);
    }
  });
});

describe('admins and their second factor', () => {
  it('enrol TOTP, get recovery codes, and then need a code to sign in', async () => {
    const admin = await addUser('admin');
    const first = await signIn(admin.username);
    expect(await first.response.json()).toMatchObject({ mfa: false, needsTotpEnrolment: true });
    expect((await call('GET', '/api/admin/users', { cookie: first.cookie! })).status).toBe(403);
    const enrol = await call('POST', '/api/session/totp', { cookie: first.cookie!, body: { invite: await addInvite(admin, 'totp') } });
    const { secret, uri } = await enrol.json<{ secret: string; uri: string }>();
    expect(uri).toMatch(/^otpauth:\/\/totp\/Tessera:/);
    const stored = await env.DB.prepare('SELECT totp_secret FROM users WHERE id = ?').bind(admin.id).first<{ totp_secret: string }>();
    expect(stored!.totp_secret).not.toContain(secret);
    const confirm = await call('POST', '/api/session/totp/confirm', {
      cookie: first.cookie!,
      body: { code: totpCode(secret, Date.now() - 30_000) },
    });
    expect(confirm.status).toBe(200);
    const { recoveryCodes } = await confirm.json<{ recoveryCodes: string[] }>();
    expect(recoveryCodes).toHaveLength(10);
    // 128 bits each (32 hex digits), all different: their plain SHA-256 cannot be searched.
    for (const code of recoveryCodes) expect(code).toMatch(/^[0-9a-f]{4}(-[0-9a-f]{4}){7}$/);
    expect(new Set(recoveryCodes).size).toBe(10);
    expect((await call('GET', '/api/admin/users', { cookie: first.cookie! })).status).toBe(200);

    const noCode = await signIn(admin.username);
    expect(noCode.response.status).toBe(401);
    expect((await noCode.response.json<{ error: { code: string } }>()).error.code).toBe('totp_required');
    expect((await signIn(admin.username, PASSWORD, '000000')).response.status).toBe(401);
    // One code, taken once: computed again, it could be the next step's (a valid, unused code) once
    // the 30 s step turns between the two sign-ins.
    const code = totpCode(secret);
    const withCode = await signIn(admin.username, PASSWORD, code);
    expect(withCode.response.status).toBe(200);
    // The same code works only once.
    expect((await signIn(admin.username, PASSWORD, code)).response.status).toBe(401);
    const recovery = await signIn(admin.username, PASSWORD, recoveryCodes[0]);
    expect(recovery.response.status).toBe(200);
    expect((await signIn(admin.username, PASSWORD, recoveryCodes[0])).response.status).toBe(401);
    // Enrolled: the enrolment code is gone.
    expect(await env.DB.prepare('SELECT count(*) AS n FROM invites WHERE user_id = ?').bind(admin.id).first('n')).toBe(0);
  });

  it('enrol only with a live enrolment code made for that account: a password alone sets up nothing', async () => {
    const admin = await addUser('admin');
    const other = await addUser('admin');
    const { cookie } = await signIn(admin.username);
    const secretOf = async () =>
      (await env.DB.prepare('SELECT totp_secret FROM users WHERE id = ?').bind(admin.id).first<{ totp_secret: string | null }>())!
        .totp_secret;
    const attempts = [
      undefined,
      {},
      { invite: 'not a code' },
      { invite: '0000-0000-0000-0000-0000-0000-0000-0000' },
      { invite: await addInvite(other, 'totp') },
      { invite: await addInvite(admin, 'password') },
      { invite: await addInvite(admin, 'totp', Date.now() - 31 * 60_000) },
    ];
    for (const body of attempts) {
      const refused = await call('POST', '/api/session/totp', { cookie: cookie!, ...(body ? { body } : {}) });
      expect(refused.status, JSON.stringify(body)).toBe(400);
      expect(await secretOf()).toBeNull();
    }
    const denied = await env.DB.prepare(
      "SELECT count(*) AS n FROM audit_log WHERE action = 'user.totp_enrol_start' AND actor_id = ? AND outcome = 'denied'",
    )
      .bind(admin.id)
      .first('n');
    // Seven refusals, audited in aggregate: the first one's row (the rest are counted, auth/budgets.ts).
    expect(denied).toBe(1);
    // A live one works, and can start the set-up again (a reload) until it is confirmed.
    const invite = await addInvite(admin, 'totp');
    expect((await call('POST', '/api/session/totp', { cookie: cookie!, body: { invite } })).status).toBe(200);
    expect((await call('POST', '/api/session/totp', { cookie: cookie!, body: { invite } })).status).toBe(200);
    expect(await secretOf()).not.toBeNull();
  });

  /** An admin part-way through enrolment: signed in with the password, the set-up started; the secret and the session. */
  async function enrolling(invite?: string): Promise<{ admin: TestUser; cookie: string; secret: string }> {
    const admin = await addUser('admin');
    const { cookie } = await signIn(admin.username);
    const start = await call('POST', '/api/session/totp', {
      cookie: cookie!,
      body: { invite: invite ?? (await addInvite(admin, 'totp')) },
    });
    return { admin, cookie: cookie!, secret: (await start.json<{ secret: string }>()).secret };
  }
  const confirm = (cookie: string, code: string) => call('POST', '/api/session/totp/confirm', { cookie, body: { code } });

  it('throttle the enrolment confirm on the account: of 30 wrong codes sent at once, at most 6 are checked', async () => {
    const { cookie, secret } = await enrolling();
    const answers = await Promise.all(Array.from({ length: 30 }, (_, i) => confirm(cookie, String(100000 + i))));
    const statuses = answers.map((r) => r.status);
    expect(statuses.filter((s) => s === 400).length).toBeLessThanOrEqual(6);
    expect(statuses.filter((s) => s === 429).length).toBeGreaterThanOrEqual(24);
    // The right code waits too: guessing does not go on while the wait lasts.
    expect((await confirm(cookie, totpCode(secret))).status).toBe(429);
  });

  it('confirm only while the enrolment code is live', async () => {
    const { admin, cookie, secret } = await enrolling();
    await env.DB.prepare("UPDATE invites SET expires_at = ? WHERE user_id = ? AND purpose = 'totp'")
      .bind(Date.now() - 1, admin.id)
      .run();
    const late = await confirm(cookie, totpCode(secret));
    expect(late.status).toBe(409);
    expect((await late.json<{ error: { code: string } }>()).error.code).toBe('enrolment_expired');
    expect(await env.DB.prepare('SELECT totp_enabled FROM users WHERE id = ?').bind(admin.id).first('totp_enabled')).toBe(0);
    expect((await call('GET', '/api/admin/users', { cookie })).status).toBe(403);
  });

  it('two confirms at once enable once: the recovery codes kept are the ones the one success showed', async () => {
    const { admin, cookie, secret } = await enrolling();
    const code = totpCode(secret);
    // All three have loaded the account (not yet enrolled) before any body arrives, as a double submit does.
    const held = [1, 2, 3].map(() => heldCall('POST', '/api/session/totp/confirm', { cookie, body: { code } }));
    await new Promise((resolve) => setTimeout(resolve, 200));
    for (const request of held) request.release();
    const answers = await Promise.all(held.map((request) => request.response));
    const ok = answers.filter((r) => r.status === 200);
    expect(ok).toHaveLength(1);
    for (const r of answers.filter((r) => r.status !== 200)) expect([409, 429]).toContain(r.status);
    const { recoveryCodes } = await ok[0]!.json<{ recoveryCodes: string[] }>();
    const stored = await env.DB.prepare('SELECT code_hash FROM recovery_codes WHERE user_id = ? ORDER BY code_hash')
      .bind(admin.id)
      .all<{ code_hash: string }>();
    const shown = (await Promise.all(recoveryCodes.map((c) => hashOneTimeCode(c)))).sort();
    expect(stored.results.map((r) => r.code_hash)).toEqual(shown);
    expect((await signIn(admin.username, PASSWORD, recoveryCodes[3])).response.status).toBe(200);
  });

  it('an admin makes an enrolment code for another account, and none for one already enrolled', async () => {
    const admin = await addUser('admin');
    const fresh = await addUser('admin');
    const enrolled = await addUser('admin', { totpSecret: 'JBSWY3DPEHPK3PXPJBSWY3DPEHPK3PXP' });
    const cookie = await sessionCookie(admin);
    const made = await call('POST', `/api/admin/users/${fresh.id}/invite`, { cookie, body: { purpose: 'totp' } });
    expect(made.status).toBe(201);
    const { invite } = await made.json<{ invite: { code: string; expiresAt: number } }>();
    expect(invite.expiresAt - Date.now()).toBeLessThanOrEqual(30 * 60_000);
    expect(invite.expiresAt - Date.now()).toBeGreaterThan(29 * 60_000);
    const freshCookie = (await signIn(fresh.username)).cookie!;
    expect((await call('POST', '/api/session/totp', { cookie: freshCookie, body: { invite: invite.code } })).status).toBe(200);
    expect((await call('POST', `/api/admin/users/${enrolled.id}/invite`, { cookie, body: { purpose: 'totp' } })).status).toBe(409);
    expect((await call('POST', `/api/admin/users/${fresh.id}/invite`, { cookie, body: { purpose: 'everything' } })).status).toBe(400);
    const audited = await env.DB.prepare(
      "SELECT detail FROM audit_log WHERE action = 'user.invite' AND target = ? ORDER BY seq DESC LIMIT 1",
    )
      .bind(fresh.id)
      .first<{ detail: string }>();
    expect(audited!.detail).not.toContain(invite.code);
  });

  it('a user on a one-time password must change it before anything else', async () => {
    const user = await addUser('clinician', { mustChange: true });
    const cookie = await sessionCookie(user);
    const refused = await call('GET', '/api/datasets', { cookie });
    expect(refused.status).toBe(403);
    expect((await refused.json<{ error: { code: string } }>()).error.code).toBe('password_change_required');
  });
});

describe('invitation links', () => {
  const chosen = 'a passphrase I chose myself 2026';

  it('let an invited account choose its password once, then sign in with it', async () => {
    const admin = await addUser('admin');
    const made = await call('POST', '/api/admin/users', {
      cookie: await sessionCookie(admin),
      body: { username: `invited-${crypto.randomUUID().slice(0, 6)}`, role: 'clinician', delivery: 'invite' },
    });
    expect(made.status).toBe(201);
    const { user, invite, oneTimePassword } = await made.json<{
      user: { id: string; username: string };
      invite: { code: string; purpose: string; expiresAt: number };
      oneTimePassword?: string;
    }>();
    expect(oneTimePassword).toBeUndefined();
    expect(invite.purpose).toBe('password');
    expect(invite.expiresAt - Date.now()).toBeGreaterThan(71 * 3600_000);
    // A weak password is refused and the invitation stays usable.
    const weak = await call('POST', '/api/invites/accept', { body: { code: invite.code, password: 'password1234' } });
    expect(weak.status).toBe(400);
    const accepted = await call('POST', '/api/invites/accept', { body: { code: invite.code, password: chosen } });
    expect(accepted.status).toBe(200);
    expect(accepted.headers.get('Set-Cookie')).toMatch(/^__Host-tessera=/);
    expect(await accepted.json()).toMatchObject({ user: { id: user.id, mustChangePassword: false }, mfa: false });
    // Used once: the same link again changes nothing.
    const again = await call('POST', '/api/invites/accept', { body: { code: invite.code, password: 'somebody else tries this 2026' } });
    expect(again.status).toBe(400);
    expect((await signIn(user.username, chosen)).response.status).toBe(200);
    expect((await signIn(user.username, 'somebody else tries this 2026')).response.status).toBe(401);
  });

  it('refuse an expired invitation, one for a second factor, and one of a disabled account', async () => {
    const user = await addUser('clinician', { mustChange: true });
    const disabled = await addUser('clinician', { disabled: true });
    for (const code of [
      await addInvite(user, 'password', Date.now() - 4 * 24 * 3600_000),
      await addInvite(user, 'totp'),
      await addInvite(disabled, 'password'),
      '0000-0000-0000-0000-0000-0000-0000-0000',
    ]) {
      const refused = await call('POST', '/api/invites/accept', { body: { code, password: chosen } });
      expect(refused.status).toBe(400);
      expect((await refused.json<{ error: { fields: Record<string, string> } }>()).error.fields['code']).toMatch(/not valid|expired/);
    }
    expect((await signIn(user.username, chosen)).response.status).toBe(401);
  });

  it('end the sessions the account had, and two submits at once set the password once', async () => {
    const user = await addUser('clinician');
    const old = await sessionCookie(user);
    const code = await addInvite(user, 'password');
    const [a, b] = await Promise.all([
      call('POST', '/api/invites/accept', { body: { code, password: chosen } }),
      call('POST', '/api/invites/accept', { body: { code, password: `${chosen} but other` } }),
    ]);
    expect([a.status, b.status].filter((s) => s === 200)).toHaveLength(1);
    expect((await call('GET', '/api/session', { cookie: old })).status).toBe(401);
    const winner = a.status === 200 ? chosen : `${chosen} but other`;
    expect((await signIn(user.username, winner)).response.status).toBe(200);
  });
});

describe('the profile', () => {
  it('changes one’s own name, email and phone, refusing bad ones, and nothing else', async () => {
    const user = await addUser('viewer');
    const cookie = await sessionCookie(user);
    const changed = await call('PATCH', '/api/profile', {
      cookie,
      body: { name: 'Dr Grace Hopper', email: 'grace@example.org', phone: '+1 (555) 0100', role: 'admin' },
    });
    expect(changed.status).toBe(200);
    expect(await changed.json()).toMatchObject({
      user: { name: 'Dr Grace Hopper', email: 'grace@example.org', phone: '+1 (555) 0100', role: 'viewer' },
    });
    for (const body of [{ email: 'not an email' }, { phone: 'call me' }, { name: 'x'.repeat(201) }]) {
      expect((await call('PATCH', '/api/profile', { cookie, body })).status).toBe(400);
    }
    expect(await (await call('GET', '/api/session', { cookie })).json()).toMatchObject({ user: { email: 'grace@example.org' } });
  });

  it('lists one’s sessions and signs out everywhere else, keeping this one', async () => {
    const user = await addUser('clinician');
    const elsewhere = await sessionCookie(user);
    const here = await sessionCookie(user);
    const listed = await (await call('GET', '/api/profile/sessions', { cookie: here })).json<{
      sessions: Array<{ current: boolean; userAgent: string }>;
    }>();
    expect(listed.sessions).toHaveLength(2);
    expect(listed.sessions.filter((s) => s.current)).toHaveLength(1);
    expect(JSON.stringify(listed)).not.toMatch(/[0-9a-f]{64}/);
    const ended = await call('DELETE', '/api/profile/sessions', { cookie: here });
    expect(await ended.json()).toEqual({ ended: 1 });
    expect((await call('GET', '/api/session', { cookie: elsewhere })).status).toBe(401);
    expect((await call('GET', '/api/session', { cookie: here })).status).toBe(200);
  });

  it('makes new recovery codes after a TOTP check; the old ones stop working; guesses are throttled', async () => {
    const secret = 'JBSWY3DPEHPK3PXPJBSWY3DPEHPK3PXP';
    const admin = await addUser('admin', { totpSecret: secret });
    const cookie = await sessionCookie(admin);
    const wrong = await call('POST', '/api/profile/recovery-codes', { cookie, body: { code: '000000' } });
    expect(wrong.status).toBe(400);
    // One code, taken once (computed again, it could be the next step's once the 30 s step turns).
    const code = totpCode(secret);
    const first = await (await call('POST', '/api/profile/recovery-codes', { cookie, body: { code } })).json<{
      recoveryCodes: string[];
    }>();
    expect(first.recoveryCodes).toHaveLength(10);
    // The same TOTP code works once.
    expect((await call('POST', '/api/profile/recovery-codes', { cookie, body: { code } })).status).toBe(400);
    const second = await (
      await call('POST', '/api/profile/recovery-codes', { cookie, body: { code: totpCode(secret, Date.now() + 30_000) } })
    ).json<{ recoveryCodes: string[] }>();
    expect((await signIn(admin.username, PASSWORD, first.recoveryCodes[0])).response.status).toBe(401);
    expect((await signIn(admin.username, PASSWORD, second.recoveryCodes[0])).response.status).toBe(200);
    const guesses = [];
    for (let i = 0; i < 7; i++)
      guesses.push((await call('POST', '/api/profile/recovery-codes', { cookie, body: { code: '123456' } })).status);
    expect(guesses).toContain(429);
  });
});
