import { env, exports } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import { authorizeMontage } from '../../worker/src/routes/montages';
import { signMontageUrl } from '../../worker/src/montage-urls';
import { sha256Hex } from '../../worker/src/auth/encoding';
import { addDataset, addUser, call, grant, sessionCookie, ORIGIN, type TestUser } from './helpers';

let user: TestUser;
let cookie: string;
let dataset: { id: string; prefix: string; page: Uint8Array };
/** A montage request with a session cookie (the user's own by default; null: none). */
const get = (url: string, headers: Record<string, string> = {}, withCookie: string | null = cookie) =>
  exports.default.fetch(new Request(`${ORIGIN}${url}`, { headers: { ...headers, ...(withCookie ? { Cookie: withCookie } : {}) } }));
/** Who a URL is signed for: the user and the session behind a cookie. */
const signer = async (u: TestUser, c: string) => ({ userId: u.id, tokenHash: await sha256Hex(c.split('=')[1]!) });

beforeAll(async () => {
  user = await addUser('viewer');
  cookie = await sessionCookie(user);
  dataset = await addDataset();
  await grant(user, dataset.id);
});

async function pageUrl(): Promise<string> {
  const response = await call('GET', `/api/datasets/${dataset.id}`, { cookie });
  const body = await response.json<{ pages: Array<{ url: string }>; manifestUrl: string; expiresAt: number }>();
  expect(body.expiresAt - Date.now()).toBeLessThanOrEqual(5 * 60 * 1000);
  return body.pages[0]!.url;
}

describe('signed montage URLs', () => {
  it('serve the page with a fixed content type, an ETag, ranges and conditional requests', async () => {
    const url = await pageUrl();
    const full = await get(url);
    expect(full.status).toBe(200);
    expect(full.headers.get('Content-Type')).toBe('image/png');
    expect(new Uint8Array(await full.arrayBuffer())).toEqual(dataset.page);
    expect(full.headers.get('X-Content-Type-Options')).toBe('nosniff');
    const etag = full.headers.get('ETag')!;
    expect(etag).toMatch(/^"/);
    const part = await get(url, { Range: 'bytes=100-199' });
    expect(part.status).toBe(206);
    expect(part.headers.get('Content-Range')).toBe(`bytes 100-199/${dataset.page.length}`);
    expect(new Uint8Array(await part.arrayBuffer())).toEqual(dataset.page.slice(100, 200));
    const cached = await get(url, { 'If-None-Match': etag });
    expect(cached.status).toBe(304);
  });

  it('serve the manifest as JSON whatever the request asks for', async () => {
    const response = await call('GET', `/api/datasets/${dataset.id}`, { cookie });
    const { manifestUrl } = await response.json<{ manifestUrl: string }>();
    const manifest = await get(manifestUrl, { Accept: 'text/html' });
    expect(manifest.headers.get('Content-Type')).toBe('application/json');
    expect(await manifest.json()).toMatchObject({ format: 'tessera-montage' });
  });

  it('have exactly one spelling: no leading zeros, no spare signature bits', async () => {
    const url = new URL(await pageUrl(), ORIGIN);
    const sig = url.searchParams.get('sig')!;
    const last = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';
    // The 43rd character carries 4 bits of the signature; its 2 spare bits must be zero.
    const spare = last[last.indexOf(sig.at(-1)!) ^ 1]!;
    for (const [key, value] of [
      ['exp', `0${url.searchParams.get('exp')}`],
      ['sig', sig.slice(0, 42) + spare],
    ] as const) {
      const copy = new URL(url);
      copy.searchParams.set(key, value);
      expect((await get(copy.pathname + copy.search)).status).toBe(403);
    }
  });

  it('stop working when they expire', async () => {
    const { url } = await signMontageUrl(
      env.MONTAGE_URL_KEY,
      await signer(user, cookie),
      dataset.id,
      dataset.prefix,
      'page-000.png',
      Date.now() - 6 * 60 * 1000,
    );
    const response = await get(url);
    expect(response.status).toBe(403);
    expect(await response.text()).toBe('Forbidden');
  });

  it('stop working at once when the grant is revoked or the user disabled', async () => {
    const other = await addUser('viewer');
    await grant(other, dataset.id);
    const theirs = await sessionCookie(other);
    const { url } = await signMontageUrl(env.MONTAGE_URL_KEY, await signer(other, theirs), dataset.id, dataset.prefix, 'page-000.png');
    expect((await get(url, {}, theirs)).status).toBe(200);
    await env.DB.prepare('DELETE FROM dataset_grants WHERE user_id = ?').bind(other.id).run();
    expect((await get(url, {}, theirs)).status).toBe(403);
    await grant(other, dataset.id);
    await env.DB.prepare('UPDATE users SET disabled = 1 WHERE id = ?').bind(other.id).run();
    expect((await get(url, {}, theirs)).status).toBe(403);
  });

  it('are bound to the session they were signed for: not without its cookie, not for another user, not after sign-out, and never cached', async () => {
    const url = await pageUrl();
    const served = await get(url);
    expect(served.status).toBe(200);
    expect(served.headers.get('Cache-Control')).toBe('no-store');
    expect((await get(url, {}, null)).status).toBe(403);
    // Copied to another signed-in user who holds the same grant.
    const colleague = await addUser('viewer');
    await grant(colleague, dataset.id);
    expect((await get(url, {}, await sessionCookie(colleague))).status).toBe(403);
    // The same user's other session (another browser) cannot use it either.
    expect((await get(url, {}, await sessionCookie(user))).status).toBe(403);
    // Kept after signing out.
    const leaving = await addUser('viewer');
    await grant(leaving, dataset.id);
    const leavingCookie = await sessionCookie(leaving);
    const answer = await (await call('GET', `/api/datasets/${dataset.id}`, { cookie: leavingCookie })).json<{
      pages: Array<{ url: string }>;
    }>();
    expect((await get(answer.pages[0]!.url, {}, leavingCookie)).status).toBe(200);
    expect((await call('DELETE', '/api/session', { cookie: leavingCookie })).status).toBe(200);
    expect((await get(answer.pages[0]!.url, {}, leavingCookie)).status).toBe(403);
  });

  it('accept none of 10,000 random mutations of a valid URL (the last 300 through HTTP too)', async () => {
    const valid = await pageUrl();
    expect((await get(valid)).status).toBe(200);
    const session = await signer(user, cookie);
    const alphabet = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_=&?/%.';
    let seed = 12345;
    const next = (n: number) => {
      seed = (Math.imul(seed, 1103515245) + 12345) >>> 0;
      return seed % n;
    };
    const a = new URL(valid, ORIGIN);
    /** Only an edit that leaves the signed request the same (e.g. an unknown extra parameter) may pass. */
    const decoded = (u: URL) => {
      try {
        return decodeURIComponent(u.pathname);
      } catch {
        return u.pathname;
      }
    };
    const unchanged = (b: URL) =>
      decoded(a) === decoded(b) && ['u', 'exp', 'sig'].every((k) => a.searchParams.get(k) === b.searchParams.get(k));
    let accepted = 0;
    let tried = 0;
    while (tried < 10_000) {
      const chars = [...valid];
      for (let e = 1 + next(3); e > 0; e--) {
        const at = next(chars.length);
        const kind = next(3);
        if (kind === 0) chars[at] = alphabet[next(alphabet.length)]!;
        else if (kind === 1) chars.splice(at, 1);
        else chars.splice(at, 0, alphabet[next(alphabet.length)]!);
      }
      const mutated = chars.join('');
      if (mutated === valid || !mutated.startsWith('/')) continue;
      tried++;
      const b = new URL(mutated, ORIGIN);
      const parts = b.pathname.split('/');
      // The route's own parameters, decoded as the router decodes them.
      const safe = (s: string) => {
        try {
          return decodeURIComponent(s);
        } catch {
          return s;
        }
      };
      const passes =
        parts.length === 4 &&
        parts[1] === 'montages' &&
        (await authorizeMontage(env, safe(parts[2]!), safe(parts[3]!), b.searchParams, session)) !== null;
      let viaHttp = false;
      if (tried > 9_700) {
        const response = await get(mutated);
        await response.arrayBuffer();
        viaHttp = response.status === 200;
      }
      if ((passes || viaHttp) && !unchanged(b)) accepted++;
    }
    expect(tried).toBe(10_000);
    expect(accepted).toBe(0);
  }, 120_000);
});

describe('a coarse level', () => {
  it("is signed after the full pages and served as they are; it counts in the dataset's cost", async () => {
    const coarse = await addDataset('Large study', { coarse: true });
    await grant(user, coarse.id);
    const body = await (await call('GET', `/api/datasets/${coarse.id}`, { cookie })).json<{
      pages: Array<{ file: string; url: string }>;
    }>();
    expect(body.pages.map((p) => p.file)).toEqual(['page-000.png', 'coarse-000.png']);
    const served = await get(body.pages[1]!.url);
    expect(served.status).toBe(200);
    expect(new Uint8Array(await served.arrayBuffer())).toEqual(coarse.coarse);
    // A coarse file name signed for a dataset without one is still only what R2 holds: refused.
    const missing = await signMontageUrl(env.MONTAGE_URL_KEY, await signer(user, cookie), dataset.id, dataset.prefix, 'coarse-000.png');
    expect((await get(missing.url)).status).toBe(403);
  });
});

describe('dataset thumbnails', () => {
  it('come in the list as signed URLs bound to the user; others cannot use them', async () => {
    const withThumb = await addDataset('With a thumbnail');
    const row = await env.DB.prepare('SELECT manifest FROM datasets WHERE id = ?').bind(withThumb.id).first<{ manifest: string }>();
    const thumb = crypto.getRandomValues(new Uint8Array(300));
    await env.MONTAGES.put(`${withThumb.prefix}/thumbnail.png`, thumb);
    const manifest = {
      ...JSON.parse(row!.manifest),
      thumbnail: { file: 'thumbnail.png', width: 120, height: 160, bytes: 300, sha256: '0'.repeat(64) },
    };
    await env.DB.prepare('UPDATE datasets SET manifest = ? WHERE id = ?').bind(JSON.stringify(manifest), withThumb.id).run();
    await grant(user, withThumb.id);
    const { datasets } = await (await call('GET', '/api/datasets', { cookie })).json<{
      datasets: Array<{ id: string; thumbnail: { url: string; width: number; height: number } | null }>;
    }>();
    const listed = datasets.find((d) => d.id === withThumb.id)!;
    expect(listed.thumbnail).toMatchObject({ width: 120, height: 160 });
    expect(datasets.find((d) => d.id === dataset.id)!.thumbnail).toBeNull();
    const image = await get(listed.thumbnail!.url);
    expect(image.status).toBe(200);
    expect(image.headers.get('Content-Type')).toBe('image/png');
    expect(new Uint8Array(await image.arrayBuffer())).toEqual(thumb);
    // The URL names its user: another one (even with a grant) gets the plain 403.
    const other = await addUser('viewer');
    await grant(other, withThumb.id);
    const theirs = await sessionCookie(other);
    const forged = listed.thumbnail!.url.replace(`u=${user.id}`, `u=${other.id}`);
    expect((await get(forged, {}, theirs)).status).toBe(403);
    expect((await get(listed.thumbnail!.url, {}, theirs)).status).toBe(403);
  });
});
