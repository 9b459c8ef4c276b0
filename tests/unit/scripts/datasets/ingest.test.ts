import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { addDataset, listDatasets, removeDataset } from '../../../../scripts/datasets/ingest';
import { ctPhantom } from '../../../../scripts/datasets/phantom';
import { seedSamples } from '../../../../scripts/datasets/samples';
import { inlineParams, sqlLiteral } from '../../../../scripts/lib/store';
import { useLocalStore } from '../local-store';

const local = useLocalStore('datasets');
const persist = local.folder;
const rowsWithPrefix = async (prefix: string) =>
  (await local.store().query<{ n: number }>('SELECT count(*) AS n FROM datasets WHERE object_prefix = ?', [prefix]))[0]!.n;

describe('dataset ingest', () => {
  it('converts, uploads under a random prefix and registers the dataset; removal cascades', async () => {
    const input = join(persist, 'phantom.nrrd');
    writeFileSync(input, ctPhantom([24, 24, 16]));
    const added = await addDataset(local.store(), input, { title: 'Phantom', description: 'test' }, { modality: 'CT' });
    expect(added.objectPrefix).toMatch(/^datasets\/[0-9a-f]{24}$/);
    expect(added.objectPrefix).not.toContain('phantom');
    const [row] = await local
      .store()
      .query<{ title: string; modality: string; manifest: string }>('SELECT title, modality, manifest FROM datasets WHERE id = ?', [
        added.id,
      ]);
    expect(row).toMatchObject({ title: 'Phantom', modality: 'CT' });
    expect(JSON.parse(row!.manifest).value.unit).toBe('HU');
    const stored = await local.store().getObject(`${added.objectPrefix}/manifest.json`);
    expect(JSON.parse(new TextDecoder().decode(stored!))).toEqual(JSON.parse(row!.manifest));
    expect(await local.store().getObject(`${added.objectPrefix}/page-000.png`)).toHaveLength(added.manifest.pages[0]!.bytes);

    const now = Date.now();
    await local
      .store()
      .run("INSERT INTO users (id, username, role, password_hash, created_at, updated_at) VALUES ('u1', 'ann', 'viewer', 'x', ?, ?)", [
        now,
        now,
      ]);
    await local.store().run('INSERT INTO dataset_grants (dataset_id, user_id, granted_at) VALUES (?, ?, ?)', [added.id, 'u1', now]);
    const removed = await removeDataset(local.store(), added.id);
    // The pages, the thumbnail and the manifest.
    expect(removed.objects).toBe(added.manifest.pages.length + 2);
    expect(await local.store().getObject(`${added.objectPrefix}/thumbnail.png`)).toBeNull();
    expect(await rowsWithPrefix(added.objectPrefix)).toBe(0);
    expect(await local.store().getObject(`${added.objectPrefix}/manifest.json`)).toBeNull();
    expect(await local.store().getObject(`${added.objectPrefix}/page-000.png`)).toBeNull();
    expect(await local.store().query('SELECT * FROM dataset_grants WHERE dataset_id = ?', [added.id])).toEqual([]);
    const actions = await local.store().query<{ action: string }>('SELECT action FROM audit_log WHERE target = ? ORDER BY seq', [added.id]);
    expect(actions.map((a) => a.action)).toEqual(['dataset.add', 'dataset.remove']);
  });

  it('registers nothing when the input is bad', async () => {
    const before = (await listDatasets(local.store())).length;
    const input = join(persist, 'bad.nii');
    writeFileSync(input, new Uint8Array(500));
    await expect(addDataset(local.store(), input, { title: 'Bad' })).rejects.toThrow(/not a NIfTI file/);
    await expect(addDataset(local.store(), input, { title: '' })).rejects.toThrow(/--title/);
    expect((await listDatasets(local.store())).length).toBe(before);
  });

  it('removes the objects before the row: when R2 fails part-way, the dataset stays to remove again', async () => {
    const input = join(persist, 'phantom-r2.nrrd');
    writeFileSync(input, ctPhantom([16, 16, 8]));
    const added = await addDataset(local.store(), input, { title: 'R2 failing' }, { modality: 'CT' });
    const failing = {
      ...local.store(),
      deleteObjects: async () => {
        throw new Error('R2 is unavailable');
      },
    };
    await expect(removeDataset(failing, added.id)).rejects.toThrow(/R2 is unavailable/);
    expect(await rowsWithPrefix(added.objectPrefix)).toBe(1);
    await removeDataset(local.store(), added.id);
    expect(await rowsWithPrefix(added.objectPrefix)).toBe(0);
    expect(await local.store().getObject(`${added.objectPrefix}/manifest.json`)).toBeNull();
  });

  it('refuses to remove a dataset that does not exist', async () => {
    await expect(removeDataset(local.store(), 'no-such-id')).rejects.toThrow(/no dataset with id no-such-id/);
  });

  it('seeds the three samples once, MR, DICOM and CT', async () => {
    const first = await seedSamples(local.store());
    expect(first).toHaveLength(3);
    expect(await seedSamples(local.store())).toEqual([]);
    const rows = await local.store().query<{ modality: string }>('SELECT modality FROM datasets ORDER BY modality');
    expect(rows.map((r) => r.modality)).toEqual(['CT', 'MR', 'MR']);
  }, 60_000);
});

describe('SQL literals for wrangler d1 execute', () => {
  it('quotes text and refuses what cannot be quoted', () => {
    expect(sqlLiteral("O'Brien; DROP TABLE users; --")).toBe("'O''Brien; DROP TABLE users; --'");
    expect(sqlLiteral(12.5)).toBe('12.5');
    expect(sqlLiteral(null)).toBe('NULL');
    expect(() => sqlLiteral(Number.NaN)).toThrow();
    expect(() => sqlLiteral('a\0b')).toThrow();
  });

  it('replaces placeholders outside quotes only, and counts them', () => {
    expect(inlineParams("SELECT '?' , ? , ?", ["it's", 3])).toBe("SELECT '?' , 'it''s' , 3");
    expect(() => inlineParams('SELECT ?', [])).toThrow(/placeholders/);
    expect(() => inlineParams('SELECT 1', [1])).toThrow(/parameters/);
  });
});
