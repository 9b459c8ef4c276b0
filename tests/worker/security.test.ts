import { env, exports } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';
import { MAX_BODY_BYTES } from '../../worker/src/http/guards';
import { addUser, call, ORIGIN, sessionCookie } from './helpers';

const SECURITY_HEADERS = [
  'Content-Security-Policy',
  'Strict-Transport-Security',
  'X-Content-Type-Options',
  'Referrer-Policy',
  'Cross-Origin-Opener-Policy',
];

describe('CSRF and request shape', () => {
  it('refuses state changes without this site as Origin, or marked cross-site', async () => {
    const body = JSON.stringify({ username: 'a', password: 'b' });
    const post = (headers: Record<string, string>) =>
      exports.default.fetch(
        new Request(`${ORIGIN}/api/session`, { method: 'POST', headers: { 'Content-Type': 'application/json', ...headers }, body }),
      );
    const refused: Array<Record<string, string>> = [
      {},
      { Origin: 'https://evil.example' },
      { Origin: 'null' },
      { Origin: ORIGIN, 'Sec-Fetch-Site': 'cross-site' },
    ];
    for (const headers of refused) {
      const response = await post(headers);
      expect(response.status).toBe(403);
      expect((await response.json<{ error: { code: string } }>()).error.code).toBe('cross_origin');
    }
    expect((await post({ Origin: ORIGIN, 'Sec-Fetch-Site': 'same-origin' })).status).toBe(401);
  });

  it('takes JSON bodies only, and not too large ones', async () => {
    const form = await call('POST', '/api/session', {
      body: 'username=a&password=b',
      headers: { 'Content-Type': 'application/x-www-form-urlencoded' },
    });
    expect(form.status).toBe(415);
    const text = await call('POST', '/api/session', { body: '{}', headers: { 'Content-Type': 'text/plain' } });
    expect(text.status).toBe(415);
    const huge = await call('POST', '/api/session', { body: JSON.stringify({ username: 'a', password: 'x'.repeat(MAX_BODY_BYTES) }) });
    expect(huge.status).toBe(413);
    const broken = await call('POST', '/api/session', { body: '{"username": ' });
    expect(broken.status).toBe(400);
    expect((await broken.json<{ error: { code: string } }>()).error.code).toBe('invalid_json');
  });

  it('names the invalid fields', async () => {
    const response = await call('POST', '/api/session', { body: { username: '', password: 42 } });
    expect(response.status).toBe(400);
    const { error } = await response.json<{ error: { fields: Record<string, string> } }>();
    expect(Object.keys(error.fields).sort()).toEqual(['password', 'username']);
  });
});

describe('headers on every kind of answer', () => {
  it('JSON, errors, 404s and montage refusals all carry them; API answers are not cached', async () => {
    const answers = [
      await call('GET', '/api/health'),
      await call('GET', '/api/session'),
      await call('GET', '/api/nothing-here'),
      await call('POST', '/api/session', { body: '{' }),
      await exports.default.fetch(new Request(`${ORIGIN}/montages/x/page-000.png?u=a&exp=1&sig=b`)),
    ];
    for (const response of answers) {
      for (const name of SECURITY_HEADERS) expect(response.headers.get(name), `${name} on ${response.status}`).toBeTruthy();
    }
    for (const response of answers.slice(0, 4)) expect(response.headers.get('Cache-Control')).toBe('no-store');
  });

  it('a failure inside a handler becomes a plain 500 without internals', async () => {
    const admin = await addUser('admin');
    const cookie = await sessionCookie(admin);
    await env.DB.exec('ALTER TABLE dataset_grants RENAME TO dataset_grants_away');
    try {
      const response = await call('GET', '/api/admin/grants', { cookie });
      expect(response.status).toBe(500);
      const text = await response.text();
      expect(JSON.parse(text)).toEqual({ error: { code: 'internal', message: 'Something went wrong on our side.' } });
      expect(text).not.toMatch(/sqlite|dataset_grants|SELECT/i);
    } finally {
      await env.DB.exec('ALTER TABLE dataset_grants_away RENAME TO dataset_grants');
    }
  });
});

describe('hostile strings are stored and returned as plain data', () => {
  it('SQL injection and script in names, titles and descriptions', async () => {
    const admin = await addUser('admin');
    const cookie = await sessionCookie(admin);
    const evil = `Robert'); DROP TABLE users;-- <script>alert(1)</script>`;
    const created = await call('POST', '/api/admin/users', {
      cookie,
      body: { username: 'bobby.tables', role: 'viewer', name: evil, email: '' },
    });
    expect(created.status).toBe(201);
    const { user } = await created.json<{ user: { id: string; name: string } }>();
    expect(user.name).toBe(evil);
    const again = await (await call('GET', `/api/admin/users/${user.id}`, { cookie })).json<{ user: { name: string } }>();
    expect(again.user.name).toBe(evil);
    expect(await env.DB.prepare('SELECT count(*) AS n FROM users').first('n')).toBeGreaterThan(1);
    const injected = await call('GET', `/api/admin/audit?action=${encodeURIComponent("x' OR '1'='1")}`, { cookie });
    expect((await injected.json<{ entries: unknown[] }>()).entries).toEqual([]);
    const signIn = await call('POST', '/api/session', { body: { username: "' OR 1=1 --", password: "' OR 1=1 --" } });
    expect(signIn.status).toBe(401);
  });
});

describe('the audit log', () => {
  it('records sign-ins, failures and denials, and never a password, token or hash', async () => {
    const user = await addUser('viewer');
    await call('POST', '/api/session', { body: { username: user.username, password: 'definitely wrong pw' } });
    const ok = await call('POST', '/api/session', { body: { username: user.username, password: 'correct horse battery staple' } });
    const cookie = /^(__Host-tessera=[^;]*)/.exec(ok.headers.get('Set-Cookie')!)![1]!;
    await call('GET', '/api/admin/users', { cookie });
    const { results } = await env.DB.prepare('SELECT action, outcome, detail FROM audit_log WHERE actor_id = ? ORDER BY seq')
      .bind(user.id)
      .all<{ action: string; outcome: string; detail: string }>();
    expect(results.map((r) => `${r.action}:${r.outcome}`)).toEqual(['session.signin:failed', 'session.signin:ok', 'access.denied:denied']);
    const all = JSON.stringify((await env.DB.prepare('SELECT * FROM audit_log').all()).results);
    expect(all).not.toMatch(/correct horse|definitely wrong|pbkdf2/);
    expect(all).not.toContain(cookie.split('=')[1]);
  });
});
