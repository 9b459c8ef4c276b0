import { exports } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';
import { parsePacsOrigins, PacsOriginsError } from '../../contracts/pacs';
import { addUser, call, ORIGIN, sessionCookie } from './helpers';

const csp = (r: Response) => r.headers.get('Content-Security-Policy') ?? '';
const connectSrc = (r: Response) =>
  csp(r)
    .split('; ')
    .find((d) => d.startsWith('connect-src'));

describe('the admin page and the PACS it may reach', () => {
  it('is served with a CSP whose connect-src adds exactly the configured PACS origins; every other answer keeps its own', async () => {
    const page = await exports.default.fetch(new Request(`${ORIGIN}/admin/`));
    expect(page.status).toBe(200);
    expect(await page.text()).toContain('Import from PACS');
    expect(connectSrc(page)).toBe("connect-src 'self' https://pacs.example.org http://127.0.0.1:8042");
    for (const other of ['/api/health', '/admin/nothing-here']) {
      const r = await exports.default.fetch(new Request(`${ORIGIN}${other}`));
      expect(connectSrc(r), other).toBe("connect-src 'self'");
    }
  });

  it('lists the configured origins to admins only', async () => {
    const admin = await sessionCookie(await addUser('admin'));
    const clinician = await sessionCookie(await addUser('clinician'));
    expect(await (await call('GET', '/api/admin/pacs', { cookie: admin })).json()).toEqual({
      origins: ['https://pacs.example.org', 'http://127.0.0.1:8042'],
    });
    expect((await call('GET', '/api/admin/pacs', { cookie: clinician })).status).toBe(403);
  });

  it('takes origins only: no wildcard, no path, no other scheme', () => {
    expect(parsePacsOrigins('')).toEqual([]);
    expect(parsePacsOrigins(' https://a.example , http://b.example:8042/ https://a.example')).toEqual([
      'https://a.example',
      'http://b.example:8042',
    ]);
    for (const bad of ['*', 'https://*.example.org', 'https://pacs.example.org/dicom-web', 'ftp://pacs', 'pacs.example.org'])
      expect(() => parsePacsOrigins(bad), bad).toThrow(PacsOriginsError);
  });
});
