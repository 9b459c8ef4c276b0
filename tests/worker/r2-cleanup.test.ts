// R2 deletes at most 1,000 keys a call; Miniflare's local R2 has no such limit, so these tests hand
// the Worker a bucket that refuses more (and one that fails on demand), around the real local one.
import { createExecutionContext, waitOnExecutionContext } from 'cloudflare:test';
import { env } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';
import { pruneUploads } from '../../worker/src/housekeeping';
import { app } from '../../worker/src/index';
import { R2_DELETE_LIMIT } from '../../contracts/storage';
import { addUser, ORIGIN, sessionCookie, testManifest } from './helpers';

/** The real bucket, refusing a delete of more than R2_DELETE_LIMIT keys (as R2 does) or of a key `fails` names. */
function strictBucket(real: R2Bucket, fails: (key: string) => boolean = () => false): R2Bucket & { calls: number[] } {
  const calls: number[] = [];
  return new Proxy(real, {
    get(target, prop) {
      if (prop === 'calls') return calls;
      if (prop === 'delete')
        return async (keys: string | string[]) => {
          const list = Array.isArray(keys) ? keys : [keys];
          if (list.length > R2_DELETE_LIMIT) throw new Error(`R2 deletes at most ${R2_DELETE_LIMIT} keys a call, not ${list.length}`);
          if (list.some(fails)) throw new Error('R2 is unavailable');
          calls.push(list.length);
          return target.delete(keys);
        };
      const value = Reflect.get(target, prop, target) as unknown;
      return typeof value === 'function' ? value.bind(target) : value;
    },
  }) as R2Bucket & { calls: number[] };
}

/** Calls the Worker's app with another bucket in place of MONTAGES. */
async function callWith(bucket: R2Bucket, method: string, path: string, cookie: string): Promise<Response> {
  const ctx = createExecutionContext();
  const request = new Request(`${ORIGIN}${path}`, { method, headers: { Origin: ORIGIN, 'Sec-Fetch-Site': 'same-origin', Cookie: cookie } });
  const response = await app.fetch(request, { ...env, MONTAGES: bucket }, ctx);
  await waitOnExecutionContext(ctx);
  return response;
}

const under = async (prefix: string) => (await env.MONTAGES.list({ prefix: `${prefix}/`, limit: 1000 })).objects.length;

/** A dataset whose manifest names `pages` pages, all stored (with the manifest). */
async function bigDataset(pages: number): Promise<{ id: string; prefix: string }> {
  const id = crypto.randomUUID();
  const prefix = `datasets/${crypto.randomUUID().replaceAll('-', '')}`;
  const manifest = testManifest(10);
  manifest.pages = Array.from({ length: pages }, (_, i) => ({ ...manifest.pages[0]!, file: `page-${String(i).padStart(3, '0')}.png` }));
  for (let i = 0; i < pages; i += 100)
    await Promise.all(manifest.pages.slice(i, i + 100).map((p) => env.MONTAGES.put(`${prefix}/${p.file}`, new Uint8Array(10))));
  await env.MONTAGES.put(`${prefix}/manifest.json`, JSON.stringify(manifest));
  const now = Date.now();
  await env.DB.prepare(
    'INSERT INTO datasets (id, title, description, modality, object_prefix, manifest, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?)',
  )
    .bind(id, 'Thin-slice CT', '', 'CT', prefix, JSON.stringify(manifest), now, now)
    .run();
  return { id, prefix };
}

const rowOf = (id: string) => env.DB.prepare('SELECT id FROM datasets WHERE id = ?').bind(id).first();

describe('R2 clean-up', { timeout: 120_000 }, () => {
  it('deletes a dataset of 1,500 pages in calls of at most 1,000 keys, every object with it', async () => {
    const cookie = await sessionCookie(await addUser('admin'));
    const { id, prefix } = await bigDataset(1500);
    const bucket = strictBucket(env.MONTAGES);
    expect((await callWith(bucket, 'DELETE', `/api/admin/datasets/${id}`, cookie)).status).toBe(200);
    expect(bucket.calls.every((n) => n <= R2_DELETE_LIMIT)).toBe(true);
    expect(bucket.calls.reduce((a, b) => a + b, 0)).toBe(1501);
    expect(await under(prefix)).toBe(0);
    expect(await rowOf(id)).toBeNull();
  });

  it('deletes the objects before the row: when R2 fails, the dataset stays to delete again, with nothing orphaned', async () => {
    const cookie = await sessionCookie(await addUser('admin'));
    const { id, prefix } = await bigDataset(3);
    const failed = await callWith(
      strictBucket(env.MONTAGES, () => true),
      'DELETE',
      `/api/admin/datasets/${id}`,
      cookie,
    );
    expect(failed.status).toBe(500);
    expect(await failed.text()).not.toMatch(/R2 is unavailable/);
    expect(await rowOf(id)).not.toBeNull();
    expect((await callWith(strictBucket(env.MONTAGES), 'DELETE', `/api/admin/datasets/${id}`, cookie)).status).toBe(200);
    expect(await under(prefix)).toBe(0);
    expect(await rowOf(id)).toBeNull();
  });

  it('the hourly prune goes on past an upload whose objects cannot be deleted, and takes it at the next hour', async () => {
    const admin = await addUser('admin');
    const uploads = [];
    for (const title of ['stuck', 'fine']) {
      const id = crypto.randomUUID();
      const prefix = `datasets/${crypto.randomUUID().replaceAll('-', '')}`;
      const now = Date.now();
      await env.DB.batch([
        env.DB.prepare(
          'INSERT INTO uploads (id, ticket_hash, created_by, title, description, object_prefix, manifest, manifest_hash, dataset_id, created_at, expires_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, NULL, ?, ?)',
        ).bind(id, crypto.randomUUID(), admin.id, title, '', prefix, '{}', crypto.randomUUID(), now - 10_000, now - 1),
        env.DB.prepare("INSERT INTO upload_objects (upload_id, name, bytes, sha256) VALUES (?, 'page-000.png', 10, ?)").bind(
          id,
          '0'.repeat(64),
        ),
      ]);
      await env.MONTAGES.put(`${prefix}/page-000.png`, new Uint8Array(10));
      uploads.push({ id, prefix });
    }
    const [stuck, fine] = uploads as [{ id: string; prefix: string }, { id: string; prefix: string }];
    const bucket = strictBucket(env.MONTAGES, (key) => key.startsWith(`${stuck.prefix}/`));
    expect(await pruneUploads({ ...env, MONTAGES: bucket })).toBe(1);
    expect(await under(fine.prefix)).toBe(0);
    expect(await env.DB.prepare('SELECT id FROM uploads WHERE id = ?').bind(fine.id).first()).toBeNull();
    expect(await env.DB.prepare('SELECT id FROM uploads WHERE id = ?').bind(stuck.id).first()).not.toBeNull();
    expect(await pruneUploads({ ...env, MONTAGES: strictBucket(env.MONTAGES) })).toBeGreaterThanOrEqual(1);
    expect(await under(stuck.prefix)).toBe(0);
  });
});
