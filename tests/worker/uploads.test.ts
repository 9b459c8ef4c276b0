import { env, exports } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import type { MontageManifest } from '../../contracts/montage';
import { pruneUploads } from '../../worker/src/housekeeping';
import { addUser, call, heldCall, ORIGIN, sessionCookie, testManifest, testSegmentationManifest, type TestUser } from './helpers';

let admin: TestUser;
let cookie: string;
let otherCookie: string;

beforeAll(async () => {
  admin = await addUser('admin');
  cookie = await sessionCookie(admin);
  otherCookie = await sessionCookie(await addUser('admin'));
});

const hex = async (bytes: Uint8Array) =>
  Array.from(new Uint8Array(await crypto.subtle.digest('SHA-256', bytes)), (b) => b.toString(16).padStart(2, '0')).join('');

/** A manifest whose page, coarse page and thumbnail are real random bytes, with their real sizes and checksums. */
async function study(): Promise<{
  manifest: MontageManifest;
  files: Record<'page-000.png' | 'coarse-000.png' | 'thumbnail.png', Uint8Array>;
}> {
  const files = {
    'page-000.png': crypto.getRandomValues(new Uint8Array(6000)),
    'coarse-000.png': crypto.getRandomValues(new Uint8Array(400)),
    'thumbnail.png': crypto.getRandomValues(new Uint8Array(120)),
  };
  const manifest = testManifest(files['page-000.png'].length, files['coarse-000.png'].length);
  manifest.pages[0]!.sha256 = await hex(files['page-000.png']);
  manifest.coarse!.pages[0]!.sha256 = await hex(files['coarse-000.png']);
  manifest.thumbnail = {
    file: 'thumbnail.png',
    width: 4,
    height: 2,
    bytes: files['thumbnail.png'].length,
    sha256: await hex(files['thumbnail.png']),
  };
  return { manifest, files };
}

type Started = {
  upload: { id: string; objects: Array<{ name: string; verified: boolean }>; datasetId: string | null };
  ticket: string;
  resumed: boolean;
};

async function start(manifest: unknown, as = cookie, title = 'Uploaded CT', segmentations?: unknown): Promise<Response> {
  return call('POST', '/api/admin/uploads', {
    cookie: as,
    body: { title, description: 'From the admin page.', manifest, ...(segmentations ? { segmentations } : {}) },
  });
}

/** A segmentation of study()'s grid whose label page is real random bytes, with its real size and checksum. */
async function labels() {
  const page = crypto.getRandomValues(new Uint8Array(900));
  const manifest = testSegmentationManifest(page.length);
  manifest.pages[0]!.sha256 = await hex(page);
  return { manifest, page };
}

/** Sends one object as the admin page does: its bytes, image/png, the ticket. */
function put(id: string, name: string, bytes: Uint8Array, ticket: string, headers: Record<string, string> = {}): Promise<Response> {
  return exports.default.fetch(
    new Request(`${ORIGIN}/api/admin/uploads/${id}/objects/${name}`, {
      method: 'PUT',
      headers: {
        Origin: ORIGIN,
        'Sec-Fetch-Site': 'same-origin',
        Cookie: cookie,
        'Content-Type': 'image/png',
        'Content-Length': String(bytes.length),
        'X-Upload-Ticket': ticket,
        ...headers,
      },
      body: bytes,
    }),
  );
}

const complete = (id: string, ticket: string) =>
  call('POST', `/api/admin/uploads/${id}/complete`, { cookie, headers: { 'X-Upload-Ticket': ticket } });
const listed = async () =>
  (await (await call('GET', '/api/admin/datasets', { cookie })).json<{ datasets: Array<{ id: string; title: string }> }>()).datasets;

describe('uploading a study from the admin page', () => {
  it('takes each object once its size, type and SHA-256 match the manifest, and makes the dataset only when all are in', async () => {
    const { manifest, files } = await study();
    const response = await start(manifest, cookie, 'Uploaded CT one');
    expect(response.status).toBe(201);
    const { upload, ticket } = await response.json<Started>();
    expect(upload.objects.map((o) => o.name).sort()).toEqual(['coarse-000.png', 'page-000.png', 'thumbnail.png']);
    // Wrong bytes, a wrong size, a wrong type, an unknown name, no ticket, a forged ticket: refused, nothing stored.
    const forged = crypto.getRandomValues(new Uint8Array(files['page-000.png'].length));
    expect((await put(upload.id, 'page-000.png', forged, ticket)).status).toBe(400);
    expect((await put(upload.id, 'page-000.png', files['page-000.png'].subarray(1), ticket)).status).toBe(400);
    expect((await put(upload.id, 'page-000.png', files['page-000.png'], ticket, { 'Content-Type': 'text/html' })).status).toBe(415);
    expect((await put(upload.id, 'page-001.png', files['page-000.png'], ticket)).status).toBe(404);
    expect((await put(upload.id, 'page-000.png', files['page-000.png'], '')).status).toBe(403);
    expect((await put(upload.id, 'page-000.png', files['page-000.png'], 'A'.repeat(43))).status).toBe(403);
    const row = await env.DB.prepare('SELECT object_prefix FROM uploads WHERE id = ?').bind(upload.id).first<{ object_prefix: string }>();
    expect(await env.MONTAGES.head(`${row!.object_prefix}/page-000.png`)).toBeNull();
    // Another admin cannot see or feed it.
    expect((await call('GET', `/api/admin/uploads/${upload.id}`, { cookie: otherCookie })).status).toBe(404);
    // Not complete until every object is there, and not listed meanwhile.
    expect((await put(upload.id, 'page-000.png', files['page-000.png'], ticket)).status).toBe(200);
    const early = await complete(upload.id, ticket);
    expect(early.status).toBe(409);
    expect((await early.json<{ error: { message: string } }>()).error.message).toMatch(
      /2 files have not arrived yet: coarse-000.png, thumbnail.png/,
    );
    expect((await listed()).some((d) => d.title === 'Uploaded CT one')).toBe(false);
    const last = await put(upload.id, 'coarse-000.png', files['coarse-000.png'], ticket);
    expect(await last.json()).toEqual({ name: 'coarse-000.png', verified: true, remaining: 1 });
    await put(upload.id, 'thumbnail.png', files['thumbnail.png'], ticket);
    const done = await complete(upload.id, ticket);
    expect(done.status).toBe(201);
    const { dataset } = await done.json<{ dataset: { id: string; title: string; dims: number[] } }>();
    expect(dataset).toMatchObject({ title: 'Uploaded CT one', dims: [4, 4, 2] });
    expect((await listed()).some((d) => d.id === dataset.id)).toBe(true);
    // The dataset's objects are the ones sent, and its manifest is the one checked.
    const stored = await env.MONTAGES.get(`${row!.object_prefix}/page-000.png`);
    expect(new Uint8Array(await stored!.arrayBuffer())).toEqual(files['page-000.png']);
    expect(JSON.parse(await (await env.MONTAGES.get(`${row!.object_prefix}/manifest.json`))!.text())).toEqual(manifest);
    const detail = await call('GET', `/api/datasets/${dataset.id}`, { cookie });
    expect(detail.status).toBe(200);
    // A second completion (a double click) gives the same dataset, and makes no second one.
    const again = await complete(upload.id, ticket);
    expect(again.status).toBe(200);
    expect((await again.json<{ dataset: { id: string } }>()).dataset.id).toBe(dataset.id);
    expect((await listed()).filter((d) => d.title === 'Uploaded CT one')).toHaveLength(1);
    const audited = await env.DB.prepare("SELECT COUNT(*) AS n FROM audit_log WHERE action = 'dataset.upload' AND target = ?")
      .bind(dataset.id)
      .first<{ n: number }>();
    expect(audited!.n).toBe(1);
  });

  it('resumes the same study sent again: the objects already verified stay, with a fresh ticket (the old one stops working)', async () => {
    const { manifest, files } = await study();
    const first = await (await start(manifest)).json<Started>();
    await put(first.upload.id, 'page-000.png', files['page-000.png'], first.ticket);
    const second = await start(manifest, cookie, 'Renamed before resuming');
    expect(second.status).toBe(200);
    const resumed = await second.json<Started>();
    expect(resumed).toMatchObject({ resumed: true, upload: { id: first.upload.id } });
    expect(resumed.upload.objects.filter((o) => o.verified).map((o) => o.name)).toEqual(['page-000.png']);
    expect((await put(first.upload.id, 'thumbnail.png', files['thumbnail.png'], first.ticket)).status).toBe(403);
    expect((await put(first.upload.id, 'thumbnail.png', files['thumbnail.png'], resumed.ticket)).status).toBe(200);
    // The dataset takes the title sent last.
    await put(first.upload.id, 'coarse-000.png', files['coarse-000.png'], resumed.ticket);
    const done = await complete(first.upload.id, resumed.ticket);
    expect((await done.json<{ dataset: { title: string } }>()).dataset.title).toBe('Renamed before resuming');
    // Another admin sending the same study starts an upload of their own.
    expect((await start(manifest, otherCookie)).status).toBe(201);
  });

  it('carries segmentations beside the montage: their label pages are objects of the upload, registered with the dataset', async () => {
    const { manifest, files } = await study();
    const seg = await labels();
    const response = await start(manifest, cookie, 'Uploaded CT with labels', [{ title: 'AI model v1', manifest: seg.manifest }]);
    expect(response.status).toBe(201);
    const { upload, ticket } = await response.json<Started & { upload: { segmentations: Array<{ id: string; title: string }> } }>();
    const [entry] = upload.segmentations;
    expect(entry).toMatchObject({ title: 'AI model v1' });
    expect(entry!.id).toMatch(/^[0-9a-f]{24}$/);
    const labelName = `labels/${entry!.id}/page-000.png`;
    expect(upload.objects.map((o) => o.name).sort()).toEqual(['coarse-000.png', labelName, 'page-000.png', 'thumbnail.png']);
    // A label page is checked as a montage page is: the wrong bytes, or another segmentation's folder, are refused.
    expect((await put(upload.id, labelName, files['page-000.png'].subarray(0, 900), ticket)).status).toBe(400);
    expect((await put(upload.id, `labels/${'0'.repeat(24)}/page-000.png`, seg.page, ticket)).status).toBe(404);
    for (const [name, bytes] of Object.entries(files)) expect((await put(upload.id, name, bytes, ticket)).status).toBe(200);
    expect((await complete(upload.id, ticket)).status).toBe(409);
    expect((await put(upload.id, labelName, seg.page, ticket)).status).toBe(200);
    const done = await complete(upload.id, ticket);
    expect(done.status).toBe(201);
    const { dataset } = await done.json<{ dataset: { id: string } }>();
    // The dataset lists it, with its manifest as sent, and its page is served through a signed URL.
    const detail = await (await call('GET', `/api/datasets/${dataset.id}`, { cookie })).json<{
      segmentations: Array<{ id: string; title: string; manifest: unknown; pages: Array<{ url: string }> }>;
    }>();
    expect(detail.segmentations.map((s) => [s.id, s.title])).toEqual([[entry!.id, 'AI model v1']]);
    expect(detail.segmentations[0]!.manifest).toEqual(seg.manifest);
    const served = await exports.default.fetch(
      new Request(new URL(detail.segmentations[0]!.pages[0]!.url, ORIGIN), { headers: { Cookie: cookie } }),
    );
    expect(served.status).toBe(200);
    expect(new Uint8Array(await served.arrayBuffer())).toEqual(seg.page);
    const row = await env.DB.prepare('SELECT object_prefix FROM datasets WHERE id = ?').bind(dataset.id).first<{ object_prefix: string }>();
    expect(JSON.parse(await (await env.MONTAGES.get(`${row!.object_prefix}/labels/${entry!.id}/manifest.json`))!.text())).toEqual(
      seg.manifest,
    );
  });

  it('refuses a segmentation on another grid, one with extra fields, and two of one title, before anything is stored', async () => {
    const { manifest } = await study();
    const seg = await labels();
    const cases: Array<[unknown, string, RegExp]> = [
      [
        [
          {
            title: 'v1',
            manifest: { ...seg.manifest, dims: [4, 4, 3], pages: [{ ...seg.manifest.pages[0]!, sliceCount: 3, columns: 3, width: 12 }] },
          },
        ],
        'segmentations.0.manifest',
        /^Not a Tessera segmentation of this study: .*grid 4×4×3 is not the study's 4×4×2/,
      ],
      [
        [{ title: 'v1', manifest: { ...seg.manifest, seriesUid: '1.2.3' } }],
        'segmentations.0.manifest',
        /fields a Tessera segmentation does not have/,
      ],
      [
        [
          { title: 'v1', manifest: seg.manifest },
          { title: 'v1', manifest: seg.manifest },
        ],
        'segmentations.1.title',
        /share this title/,
      ],
    ];
    for (const [segmentations, field, message] of cases) {
      const before = await env.DB.prepare('SELECT COUNT(*) AS n FROM uploads').first<{ n: number }>();
      const response = await start(manifest, cookie, 'Refused labels', segmentations);
      expect(response.status).toBe(400);
      expect((await response.json<{ error: { fields: Record<string, string> } }>()).error.fields[field]).toMatch(message);
      expect(await env.DB.prepare('SELECT COUNT(*) AS n FROM uploads').first<{ n: number }>()).toEqual(before);
    }
  });

  it('refuses a manifest that is not a montage, or that carries anything more (nothing of a header rides along)', async () => {
    const { manifest } = await study();
    const bad = await start({ ...manifest, dims: [0, 4, 2] });
    expect(bad.status).toBe(400);
    expect((await bad.json<{ error: { fields: Record<string, string> } }>()).error.fields['manifest']).toMatch(
      /^Not a Tessera montage manifest/,
    );
    for (const extra of [
      { ...manifest, patientName: 'DOE^JANE' },
      { ...manifest, value: { ...manifest.value, patientId: '12345' } },
    ]) {
      const response = await start(extra);
      expect(response.status).toBe(400);
      expect((await response.json<{ error: { fields: Record<string, string> } }>()).error.fields['manifest']).toBe(
        'The manifest holds fields a Tessera montage does not have.',
      );
    }
  });

  it('removes a page that was stored just as its upload expired and was pruned', async () => {
    const { manifest, files } = await study();
    const { upload, ticket } = await (await start(manifest, cookie, 'Late page')).json<Started>();
    const { object_prefix: prefix } = (await env.DB.prepare('SELECT object_prefix FROM uploads WHERE id = ?')
      .bind(upload.id)
      .first<{ object_prefix: string }>())!;
    // The page is on its way (the ticket checked) when the upload expires and the housekeeping prunes it.
    const late = heldCall('PUT', `/api/admin/uploads/${upload.id}/objects/page-000.png`, {
      cookie,
      body: files['page-000.png'],
      headers: { 'Content-Type': 'image/png', 'X-Upload-Ticket': ticket },
    });
    await new Promise((resolve) => setTimeout(resolve, 200));
    await env.DB.prepare('UPDATE uploads SET expires_at = ? WHERE id = ?')
      .bind(Date.now() - 1, upload.id)
      .run();
    expect(await pruneUploads(env)).toBeGreaterThanOrEqual(1);
    late.release();
    const answer = await late.response;
    expect(answer.status).toBe(410);
    expect((await answer.json<{ error: { code: string } }>()).error.code).toBe('upload_expired');
    expect(await env.MONTAGES.head(`${prefix}/page-000.png`)).toBeNull();
  });

  it('removes an abandoned upload and one left past its expiry, with the objects it stored', async () => {
    for (const how of ['abandon', 'expire'] as const) {
      const { manifest, files } = await study();
      const { upload, ticket } = await (await start(manifest, cookie, `Left behind ${how}`)).json<Started>();
      await put(upload.id, 'page-000.png', files['page-000.png'], ticket);
      const { object_prefix: prefix } = (await env.DB.prepare('SELECT object_prefix FROM uploads WHERE id = ?')
        .bind(upload.id)
        .first<{ object_prefix: string }>())!;
      expect(await env.MONTAGES.head(`${prefix}/page-000.png`)).not.toBeNull();
      if (how === 'abandon') expect((await call('DELETE', `/api/admin/uploads/${upload.id}`, { cookie })).status).toBe(200);
      else {
        await env.DB.prepare('UPDATE uploads SET expires_at = ? WHERE id = ?')
          .bind(Date.now() - 1, upload.id)
          .run();
        expect((await put(upload.id, 'thumbnail.png', files['thumbnail.png'], ticket)).status).toBe(410);
        expect(await pruneUploads(env)).toBeGreaterThanOrEqual(1);
      }
      expect(await env.MONTAGES.head(`${prefix}/page-000.png`)).toBeNull();
      expect(await env.DB.prepare('SELECT id FROM uploads WHERE id = ?').bind(upload.id).first()).toBeNull();
      expect((await call('GET', `/api/admin/uploads/${upload.id}`, { cookie })).status).toBe(404);
    }
  });
});
