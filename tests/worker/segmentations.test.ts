import { env, exports } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import { readSegmentationManifest } from '../../contracts/segmentation-schema';
import type { DatasetDetail } from '../../contracts/api/datasets';
import { addDataset, addSegmentation, addUser, call, grant, sessionCookie, ORIGIN, type TestUser } from './helpers';

let reader: TestUser;
let cookie: string;
let dataset: { id: string; prefix: string };

const get = (url: string, withCookie = cookie) =>
  exports.default.fetch(new Request(`${ORIGIN}${url}`, { headers: { Cookie: withCookie } }));
const detail = async (id = dataset.id, c = cookie) => (await call('GET', `/api/datasets/${id}`, { cookie: c })).json<DatasetDetail>();

beforeAll(async () => {
  reader = await addUser('viewer');
  cookie = await sessionCookie(reader);
  dataset = await addDataset('Segmented study');
  await grant(reader, dataset.id);
});

describe('segmentations of a dataset', () => {
  it('come with the dataset, oldest first, each with its manifest and signed label-page URLs that serve its pages', async () => {
    const first = await addSegmentation(dataset, 'AI model v1');
    const second = await addSegmentation(dataset, 'manual');
    const body = await detail();
    expect(body.segmentations.map((s) => s.title)).toEqual(['AI model v1', 'manual']);
    const [entry] = body.segmentations;
    expect(entry!.id).toBe(first.id);
    expect(readSegmentationManifest(entry!.manifest, body.manifest.dims)).toEqual(first.manifest);
    expect(entry!.pages).toEqual([
      { file: 'page-000.png', url: expect.stringMatching(new RegExp(`^/montages/${dataset.id}/labels/${first.id}/page-000\\.png\\?u=`)) },
    ]);
    const page = await get(entry!.pages[0]!.url);
    expect(page.status).toBe(200);
    expect(page.headers.get('Content-Type')).toBe('image/png');
    expect(new Uint8Array(await page.arrayBuffer())).toEqual(first.page);
    const other = await get(body.segmentations[1]!.pages[0]!.url);
    expect(new Uint8Array(await other.arrayBuffer())).toEqual(second.page);
    // The sheet's light list: ids, titles and segment names, no page URL, and no audit row for issued URLs.
    const audited = () =>
      env.DB.prepare("SELECT COUNT(*) AS n FROM audit_log WHERE target = ? AND action = 'montage.urls_issued'").bind(dataset.id).first('n');
    const before = await audited();
    const names = await (await call('GET', `/api/datasets/${dataset.id}/segmentations`, { cookie })).json();
    expect(names).toEqual({
      segmentations: [
        { id: first.id, title: 'AI model v1', segments: [{ value: 1, name: 'Liver' }] },
        { id: second.id, title: 'manual', segments: [{ value: 1, name: 'Liver' }] },
      ],
    });
    expect(await audited()).toBe(before);
  });

  it('refuse a URL moved to another segmentation, one not in the table, and one after the row is gone', async () => {
    const kept = await addSegmentation(dataset, 'kept');
    const gone = await addSegmentation(dataset, 'to remove');
    const body = await detail();
    const urlOf = (id: string) => body.segmentations.find((s) => s.id === id)!.pages[0]!.url;
    // The signature covers the segmentation's folder: another id in the path fails.
    expect((await get(urlOf(kept.id).replace(kept.id, gone.id))).status).toBe(403);
    // An object in R2 that no row names is never served, even under a valid signature's shape.
    const stray = 'ab'.repeat(12);
    await env.MONTAGES.put(`${dataset.prefix}/labels/${stray}/page-000.png`, new Uint8Array(10));
    expect((await get(urlOf(kept.id).replace(kept.id, stray))).status).toBe(403);
    const url = urlOf(gone.id);
    expect((await get(url)).status).toBe(200);
    await env.DB.prepare('DELETE FROM segmentations WHERE id = ?').bind(gone.id).run();
    expect((await get(url)).status).toBe(403);
    // Names outside the folder's two kinds of file are refused before any lookup.
    expect((await get(urlOf(kept.id).replace('page-000.png', 'thumbnail.png'))).status).toBe(403);
    expect(
      (await get(`/montages/${dataset.id}/labels/${kept.id}/..%2Fpage-000.png?${new URL(urlOf(kept.id), ORIGIN).search.slice(1)}`)).status,
    ).toBe(403);
  });

  it("follow the dataset's grant: a reader without it gets neither the dataset nor its label pages", async () => {
    const { url } = (await detail()).segmentations[0]!.pages[0]!;
    const stranger = await addUser('viewer');
    const strangerCookie = await sessionCookie(stranger);
    expect((await call('GET', `/api/datasets/${dataset.id}`, { cookie: strangerCookie })).status).toBe(404);
    expect((await get(url, strangerCookie)).status).toBe(403);
    await env.DB.prepare('DELETE FROM dataset_grants WHERE dataset_id = ? AND user_id = ?').bind(dataset.id, reader.id).run();
    expect((await get(url)).status).toBe(403);
    await grant(reader, dataset.id);
    expect((await get(url)).status).toBe(200);
  });

  it('go with their dataset: its removal deletes their rows and their objects', async () => {
    const doomed = await addDataset('Doomed');
    const seg = await addSegmentation(doomed);
    const admin = await addUser('admin');
    const response = await call('DELETE', `/api/admin/datasets/${doomed.id}`, { cookie: await sessionCookie(admin) });
    expect(response.status).toBe(200);
    expect(await env.MONTAGES.get(`${doomed.prefix}/labels/${seg.id}/page-000.png`)).toBeNull();
    expect(await env.MONTAGES.get(`${doomed.prefix}/labels/${seg.id}/manifest.json`)).toBeNull();
    expect(await env.DB.prepare('SELECT COUNT(*) AS n FROM segmentations WHERE dataset_id = ?').bind(doomed.id).first('n')).toBe(0);
  });
});
