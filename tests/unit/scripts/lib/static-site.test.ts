import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { serveStatic } from '../../../../scripts/lib/static-site';

describe('serveStatic (the benchmarks’ site server)', () => {
  let dir: string;
  let server: { port: number; close: () => void };
  const held = new Uint8Array([137, 80, 78, 71, 1, 2, 3]);
  const get = (path: string) => fetch(`http://127.0.0.1:${server.port}${path}`);

  beforeAll(async () => {
    dir = mkdtempSync(join(tmpdir(), 'static-site-'));
    mkdirSync(join(dir, 'viewer'));
    writeFileSync(join(dir, 'viewer', 'index.html'), '<p>viewer</p>');
    writeFileSync(join(dir, 'app.js'), 'export {}');
    writeFileSync(join(dir, 'on-disk.png'), 'disk');
    server = await serveStatic(dir, (path) => (path === '/held/page.png' ? held : path === '/named.png' ? join(dir, 'on-disk.png') : null));
  });
  afterAll(() => {
    server.close();
    rmSync(dir, { recursive: true, force: true });
  });

  it('serves the site’s files, with a directory’s index.html, by type and length', async () => {
    const script = await get('/app.js');
    expect(script.headers.get('content-type')).toBe('text/javascript');
    expect(await script.text()).toBe('export {}');
    const page = await get('/viewer/');
    expect(page.headers.get('content-type')).toBe('text/html');
    expect(await page.text()).toBe('<p>viewer</p>');
  });

  it('answers a path the caller holds in memory with those bytes, typed by the path', async () => {
    const response = await get('/held/page.png');
    expect(response.status).toBe(200);
    expect(response.headers.get('content-type')).toBe('image/png');
    expect(response.headers.get('content-length')).toBe(String(held.length));
    expect(new Uint8Array(await response.arrayBuffer())).toEqual(held);
  });

  it('answers a path the caller names with that file, and 404 for what is not there', async () => {
    expect(await (await get('/named.png')).text()).toBe('disk');
    expect((await get('/missing.js')).status).toBe(404);
    expect((await get('/../../etc/passwd')).status).toBe(404);
  });
});
