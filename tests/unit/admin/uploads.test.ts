import { describe, expect, it } from 'vitest';
import { addUser } from '../../../scripts/admin/users';
import { listUploads, pruneUploads } from '../../../scripts/admin/uploads';
import { useLocalStore } from '../scripts/local-store';

const local = useLocalStore('uploads');

/** An unfinished upload as the Worker makes it, with one object stored and one not yet. */
async function upload(title: string, expiresAt: number, ownerId: string) {
  const store = local.store();
  const id = crypto.randomUUID();
  const prefix = `datasets/${crypto.randomUUID().replaceAll('-', '')}`;
  await store.run(
    'INSERT INTO uploads (id, ticket_hash, created_by, title, description, object_prefix, manifest, manifest_hash, dataset_id, created_at, expires_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, NULL, ?, ?)',
    [id, 'h', ownerId, title, '', prefix, '{}', crypto.randomUUID(), Date.now(), expiresAt],
  );
  await store.run(
    "INSERT INTO upload_objects (upload_id, name, bytes, sha256, verified_at) VALUES (?, 'page-000.png', 3, 'x', 1), (?, 'thumbnail.png', 3, 'y', NULL)",
    [id, id],
  );
  await store.putObject(`${prefix}/page-000.png`, Uint8Array.from([1, 2, 3]), 'image/png');
  return { id, prefix };
}

describe('the admin CLI and unfinished uploads', () => {
  it('lists them, and prunes those past their expiry (or all) with the objects they stored', async () => {
    const store = local.store();
    const { id: owner } = await addUser(store, 'pepper', { username: 'dr.uploader', role: 'admin' });
    const old = await upload('Left behind', Date.now() - 1000, owner);
    const live = await upload('Under way', Date.now() + 3600_000, owner);
    expect((await listUploads(store)).map((u) => [u.title, u.username, u.verified, u.objects])).toEqual([
      ['Left behind', 'dr.uploader', 1, 2],
      ['Under way', 'dr.uploader', 1, 2],
    ]);
    expect(await pruneUploads(store)).toBe(1);
    expect(await store.getObject(`${old.prefix}/page-000.png`)).toBeNull();
    expect(await store.getObject(`${live.prefix}/page-000.png`)).not.toBeNull();
    expect((await listUploads(store)).map((u) => u.title)).toEqual(['Under way']);
    expect(await store.query('SELECT name FROM upload_objects WHERE upload_id = ?', [old.id])).toEqual([]);
    expect(await pruneUploads(store, { all: true })).toBe(1);
    expect(await listUploads(store)).toEqual([]);
    const audited = await store.query<{ target: string }>("SELECT target FROM audit_log WHERE action = 'upload.prune' ORDER BY seq");
    expect(audited.map((a) => a.target)).toEqual([old.id, live.id]);
  });
});
