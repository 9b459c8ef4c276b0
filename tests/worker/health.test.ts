import { exports, env } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';

const get = (path: string) => exports.default.fetch(new Request(`http://tessera.test${path}`));

describe('GET /api/health', () => {
  it('reports D1 and R2 ok from real probes', async () => {
    const response = await get('/api/health');
    expect(response.status).toBe(200);
    const body = await response.json<{ status: string; d1: { ok: boolean }; r2: { ok: boolean; detail: string } }>();
    expect(body.status).toBe('ok');
    expect(body.d1.ok).toBe(true);
    expect(body.r2).toMatchObject({ ok: true, detail: 'bucket empty' });
  });

  it('sees what is really in the bucket', async () => {
    await env.MONTAGES.put('probe/object.bin', new Uint8Array([1, 2, 3]));
    const body = await (await get('/api/health')).json<{ r2: { detail: string } }>();
    expect(body.r2.detail).toBe('bucket has objects');
    await env.MONTAGES.delete('probe/object.bin');
  });

  it('answers 503 without internals when the schema is missing', async () => {
    await env.DB.exec('ALTER TABLE feedback RENAME TO feedback_gone');
    try {
      const response = await get('/api/health');
      expect(response.status).toBe(503);
      const text = await response.text();
      expect(JSON.parse(text)).toMatchObject({ status: 'degraded', d1: { ok: false }, r2: { ok: true } });
      expect(text).not.toMatch(/schema not applied|sqlite|feedback/i);
    } finally {
      await env.DB.exec('ALTER TABLE feedback_gone RENAME TO feedback');
    }
  });
});

describe('every Worker answer', () => {
  it('carries the security headers and no-store on the API', async () => {
    const response = await get('/api/health');
    expect(response.headers.get('Content-Security-Policy')).toContain("default-src 'self'");
    expect(response.headers.get('Content-Security-Policy')).toContain("frame-ancestors 'none'");
    expect(response.headers.get('Strict-Transport-Security')).toMatch(/max-age=\d+/);
    expect(response.headers.get('X-Content-Type-Options')).toBe('nosniff');
    expect(response.headers.get('Referrer-Policy')).toBe('no-referrer');
    expect(response.headers.get('Cross-Origin-Opener-Policy')).toBe('same-origin');
    expect(response.headers.get('Cache-Control')).toBe('no-store');
  });

  it('answers unknown API routes with the JSON error envelope and the headers', async () => {
    const response = await get('/api/no-such-thing');
    expect(response.status).toBe(404);
    expect(await response.json()).toEqual({ error: { code: 'not_found', message: 'No such resource.' } });
    expect(response.headers.get('X-Content-Type-Options')).toBe('nosniff');
  });
});
