import { env } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';
import { MAX_PBKDF2_ITERATIONS, PBKDF2_ITERATIONS, hashPassword, verifyPassword } from '../../worker/src/auth/password';
import { IDLE_TIMEOUT_MS, ABSOLUTE_TIMEOUT_MS } from '../../worker/src/auth/sessions';
import { totpCode } from '../../worker/src/auth/totp';
import { PASSWORD, addUser, call, sessionCookie, signIn } from './helpers';

const sha256 = async (text: string) => Array.from(new Uint8Array(await crypto.subtle.digest('SHA-256', new TextEncoder().encode(text))), (b) => b.toString(16).padStart(2, '0')).join('');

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
    const setCookie = response.headers.get('Set-Cookie')!;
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
      for (let i = 0; i < 5; i++) expect((await call('POST', '/api/session', { body: { username: name, password: 'wrong password here' } })).status).toBe(401);
      const sixth = await call('POST', '/api/session', { body: { username: name, password: 'wrong password here' } });
      expect(sixth.status).toBe(401);
      const blocked = await call('POST', '/api/session', { body: { username: name, password: PASSWORD } });
      expect(blocked.status).toBe(429);
      expect(Number(blocked.headers.get('Retry-After'))).toBeGreaterThanOrEqual(1);
    }
    const row = await env.DB.prepare('SELECT failures, locked_until, last_failure_at FROM login_throttle WHERE username_key = ?').bind(user.username.toLowerCase()).first<{ failures: number; locked_until: number; last_failure_at: number }>();
    expect(row!.failures).toBe(6);
    expect(row!.locked_until - row!.last_failure_at).toBe(1000);
  });

  it('caps failures at 100 an hour', async () => {
    const now = Date.now();
    await env.DB.prepare("INSERT INTO login_throttle (username_key, failures, window_start, hour_failures, last_failure_at, locked_until) VALUES ('hammered', 0, ?, 100, ?, 0)").bind(now - 1000, now - 1000).run();
    const response = await call('POST', '/api/session', { body: { username: 'hammered', password: 'whatever it is' } });
    expect(response.status).toBe(429);
    expect(Number(response.headers.get('Retry-After'))).toBeGreaterThan(3500);
  });
});

describe('sessions', () => {
  it('expire after 30 idle minutes', async () => {
    const user = await addUser('viewer');
    const cookie = await sessionCookie(user);
    await env.DB.prepare('UPDATE sessions SET last_seen_at = ? WHERE user_id = ?').bind(Date.now() - IDLE_TIMEOUT_MS - 1, user.id).run();
    expect((await call('GET', '/api/session', { cookie })).status).toBe(401);
    expect(await env.DB.prepare('SELECT count(*) AS n FROM sessions WHERE user_id = ?').bind(user.id).first('n')).toBe(0);
  });

  it('expire 12 hours after sign-in however active', async () => {
    const user = await addUser('viewer');
    const cookie = await sessionCookie(user);
    await env.DB.prepare('UPDATE sessions SET expires_at = ?, created_at = ? WHERE user_id = ?').bind(Date.now() - 1, Date.now() - ABSOLUTE_TIMEOUT_MS, user.id).run();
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
    const response = await call('POST', '/api/session/password', { cookie: mine, body: { current: PASSWORD, next: 'a brand new long passphrase' } });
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
    const enrol = await call('POST', '/api/session/totp', { cookie: first.cookie! });
    const { secret, uri } = await enrol.json<{ secret: string; uri: string }>();
    expect(uri).toMatch(/^otpauth:\/\/totp\/Tessera:/);
    const stored = await env.DB.prepare('SELECT totp_secret FROM users WHERE id = ?').bind(admin.id).first<{ totp_secret: string }>();
    expect(stored!.totp_secret).not.toContain(secret);
    const confirm = await call('POST', '/api/session/totp/confirm', { cookie: first.cookie!, body: { code: totpCode(secret, Date.now() - 30_000) } });
    expect(confirm.status).toBe(200);
    const { recoveryCodes } = await confirm.json<{ recoveryCodes: string[] }>();
    expect(recoveryCodes).toHaveLength(10);
    expect((await call('GET', '/api/admin/users', { cookie: first.cookie! })).status).toBe(200);

    const noCode = await signIn(admin.username);
    expect(noCode.response.status).toBe(401);
    expect((await noCode.response.json<{ error: { code: string } }>()).error.code).toBe('totp_required');
    expect((await signIn(admin.username, PASSWORD, '000000')).response.status).toBe(401);
    const withCode = await signIn(admin.username, PASSWORD, totpCode(secret));
    expect(withCode.response.status).toBe(200);
    // The same code works only once.
    expect((await signIn(admin.username, PASSWORD, totpCode(secret))).response.status).toBe(401);
    const recovery = await signIn(admin.username, PASSWORD, recoveryCodes[0]);
    expect(recovery.response.status).toBe(200);
    expect((await signIn(admin.username, PASSWORD, recoveryCodes[0])).response.status).toBe(401);
  });

  it('a user on a one-time password must change it before anything else', async () => {
    const user = await addUser('clinician', { mustChange: true });
    const cookie = await sessionCookie(user);
    const refused = await call('GET', '/api/datasets', { cookie });
    expect(refused.status).toBe(403);
    expect((await refused.json<{ error: { code: string } }>()).error.code).toBe('password_change_required');
  });
});
