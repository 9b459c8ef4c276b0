import { env } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import type { z } from 'zod';
import { DatasetAnswer } from '../../contracts/api/datasets';
import { ErrorAnswer } from '../../contracts/api/errors';
import { FeedbackCreatedAnswer } from '../../contracts/api/feedback';
import { TotpStartAnswer } from '../../contracts/api/session';
import { ROUTES, type RouteSpec } from '../../worker/src/auth/policy';
import { totpCode } from '../../worker/src/auth/totp';
import {
  addDataset,
  addSegmentation,
  addInvite,
  addUser,
  call,
  grant,
  PASSWORD,
  sessionCookie,
  TEST_VIEW as VIEW,
  testManifest,
  testSegmentationManifest,
  type TestUser,
} from './helpers';

/**
 * Every route's successful answer, parsed with the schema the route declares in contracts/api (the
 * one the site's pages are typed by), and failures with the error envelope's: a field renamed or
 * dropped on one side fails here. Each route is called once in a way that succeeds.
 */

let admin: TestUser;
let clinician: TestUser;
let dataset: { id: string; prefix: string };
let segmentationId: string;
let entryId: string;
let adminCookie: string;
let clinicianCookie: string;

interface Call {
  method?: string;
  path?: string;
  cookie?: string;
  body?: unknown;
  headers?: Record<string, string>;
}

/** How each route is called so that it succeeds; steps run in this order and may depend on earlier ones. */
const HAPPY: Record<string, () => Promise<Call>> = {
  'GET /api/health': async () => ({}),
  'GET /admin': async () => ({}),
  'GET /admin/': async () => ({}),
  'GET /api/admin/pacs': async () => ({ cookie: adminCookie }),
  'POST /api/session': async () => ({ body: { username: clinician.username, password: PASSWORD } }),
  'GET /api/session': async () => ({ cookie: clinicianCookie }),
  'POST /api/session/totp': async () => ({ cookie: await sessionCookie(enrolling), body: { invite: await addInvite(enrolling, 'totp') } }),
  'POST /api/session/totp/confirm': async () => ({ cookie: enrollingCookie, body: { code: totpCode(enrolSecret) } }),
  'GET /api/datasets': async () => ({ cookie: clinicianCookie }),
  'GET /api/datasets/:id': async () => ({ cookie: clinicianCookie }),
  'POST /api/datasets/:id/feedback': async () => ({
    cookie: clinicianCookie,
    headers: { 'Idempotency-Key': crypto.randomUUID() },
    body: {
      name: 'Dr Ada Lovelace',
      email: 'ada@example.org',
      phone: '+41 21 555 01 02',
      quality: 80,
      feature: 65,
      comments: 'Clear.',
      view: VIEW,
    },
  }),
  'GET /api/datasets/:id/feedback': async () => ({ cookie: clinicianCookie }),
  'GET /api/datasets/:id/feedback.csv': async () => ({ cookie: clinicianCookie }),
  'GET /api/datasets/:id/feedback/summary': async () => ({ cookie: clinicianCookie }),
  'DELETE /api/datasets/:id/feedback/:entry': async () => ({
    cookie: adminCookie,
    path: `/api/datasets/${dataset.id}/feedback/${entryId}`,
    body: { reason: 'A test entry.' },
  }),
  'POST /api/datasets/:id/marks': async () => ({
    cookie: clinicianCookie,
    body: { id: markId, kind: 'point', points: [[1, 1, 0]], label: 'Here', colour: '#ff0000', view: VIEW },
  }),
  'GET /api/datasets/:id/marks': async () => ({ cookie: clinicianCookie, path: `/api/datasets/${dataset.id}/marks?after=0` }),
  'PATCH /api/datasets/:id/marks/:mark': async () => ({
    cookie: clinicianCookie,
    path: `/api/datasets/${dataset.id}/marks/${markId}`,
    body: { note: 'Seen twice.' },
  }),
  'GET /api/datasets/:id/marks.csv': async () => ({ cookie: clinicianCookie }),
  'PUT /api/datasets/:id/segmentations/:segmentation/segments/:value/verdict': async () => ({
    cookie: clinicianCookie,
    path: `/api/datasets/${dataset.id}/segmentations/${segmentationId}/segments/1/verdict`,
    body: { verdict: 'correct', comment: 'The lower edge leaks.' },
  }),
  'GET /api/datasets/:id/verdicts': async () => ({ cookie: clinicianCookie }),
  'GET /api/datasets/:id/segmentations': async () => ({ cookie: clinicianCookie }),
  'GET /api/datasets/:id/verdicts.csv': async () => ({ cookie: clinicianCookie }),
  'DELETE /api/datasets/:id/segmentations/:segmentation/segments/:value/verdict': async () => ({
    cookie: clinicianCookie,
    path: `/api/datasets/${dataset.id}/segmentations/${segmentationId}/segments/1/verdict`,
  }),
  'DELETE /api/datasets/:id/marks/:mark': async () => ({ cookie: clinicianCookie, path: `/api/datasets/${dataset.id}/marks/${markId}` }),
  'GET /api/datasets/:id/room': async () => ({ cookie: clinicianCookie, headers: { Upgrade: 'websocket' } }),
  'GET /montages/:id/:file': async () => {
    const answer = await (await call('GET', `/api/datasets/${dataset.id}`, { cookie: clinicianCookie })).json<
      z.infer<typeof DatasetAnswer>
    >();
    const url = new URL(answer.pages[0]!.url, 'http://tessera.test');
    // Signed for the clinician's session: it is served with that session's cookie only.
    return { path: url.pathname + url.search, cookie: clinicianCookie };
  },
  'GET /montages/:id/labels/:segmentation/:file': async () => {
    const answer = await (await call('GET', `/api/datasets/${dataset.id}`, { cookie: clinicianCookie })).json<
      z.infer<typeof DatasetAnswer>
    >();
    const url = new URL(answer.segmentations[0]!.pages[0]!.url, 'http://tessera.test');
    return { path: url.pathname + url.search, cookie: clinicianCookie };
  },
  'POST /api/invites/accept': async () => ({
    body: { code: await addInvite(target, 'password'), password: 'an invited user chose this 2026' },
  }),
  'PATCH /api/profile': async () => ({ cookie: clinicianCookie, body: { phone: '+41 21 555 09 09' } }),
  'GET /api/profile/sessions': async () => ({ cookie: clinicianCookie }),
  'DELETE /api/profile/sessions': async () => ({ cookie: clinicianCookie }),
  'POST /api/profile/recovery-codes': async () => ({ cookie: adminCookie, body: { code: totpCode(ADMIN_SECRET) } }),
  'GET /api/admin/users': async () => ({ cookie: adminCookie }),
  'POST /api/admin/users': async () => ({
    cookie: adminCookie,
    body: { username: `new-${crypto.randomUUID().slice(0, 8)}`, role: 'viewer', name: 'New', email: 'new@example.org', phone: '' },
  }),
  'GET /api/admin/users/:id': async () => ({ cookie: adminCookie, path: `/api/admin/users/${target.id}` }),
  'PATCH /api/admin/users/:id': async () => ({ cookie: adminCookie, path: `/api/admin/users/${target.id}`, body: { name: 'Renamed' } }),
  'POST /api/admin/users/:id/password': async () => ({ cookie: adminCookie, path: `/api/admin/users/${target.id}/password` }),
  'POST /api/admin/users/:id/totp-reset': async () => ({ cookie: adminCookie, path: `/api/admin/users/${target.id}/totp-reset` }),
  'DELETE /api/admin/users/:id/sessions': async () => ({ cookie: adminCookie, path: `/api/admin/users/${target.id}/sessions` }),
  'POST /api/admin/users/:id/invite': async () => ({
    cookie: adminCookie,
    path: `/api/admin/users/${target.id}/invite`,
    body: { purpose: 'password' },
  }),
  'POST /api/admin/grants': async () => ({ cookie: adminCookie, body: { userId: target.id, datasetId: dataset.id } }),
  'GET /api/admin/grants': async () => ({ cookie: adminCookie }),
  'DELETE /api/admin/grants': async () => ({ cookie: adminCookie, body: { userId: target.id, datasetId: dataset.id } }),
  'GET /api/admin/datasets': async () => ({ cookie: adminCookie }),
  'POST /api/admin/datasets': async () => {
    const prefix = `datasets/${crypto.randomUUID().replaceAll('-', '')}`;
    await env.MONTAGES.put(`${prefix}/manifest.json`, JSON.stringify(testManifest(100)));
    return { cookie: adminCookie, body: { title: 'Registered', objectPrefix: prefix } };
  },
  'GET /api/admin/datasets/:id': async () => ({ cookie: adminCookie, path: `/api/admin/datasets/${registered}` }),
  'PATCH /api/admin/datasets/:id': async () => ({
    cookie: adminCookie,
    path: `/api/admin/datasets/${registered}`,
    body: { title: 'Retitled' },
  }),
  'DELETE /api/admin/datasets/:id': async () => ({ cookie: adminCookie, path: `/api/admin/datasets/${registered}` }),
  'POST /api/admin/uploads': async () => ({
    cookie: adminCookie,
    body: {
      title: 'Uploaded in the contract test',
      manifest: await uploadManifest(),
      segmentations: [{ title: 'Uploaded labels', manifest: await uploadSegmentation() }],
    },
  }),
  'GET /api/admin/uploads/:id': async () => ({ cookie: adminCookie, path: `/api/admin/uploads/${upload.id}` }),
  'PUT /api/admin/uploads/:id/objects/:name': async () => ({
    cookie: adminCookie,
    path: `/api/admin/uploads/${upload.id}/objects/page-000.png`,
    // ASCII, so the helper's text body is these very bytes.
    body: UPLOAD_PAGE,
    headers: { 'Content-Type': 'image/png', 'Content-Length': String(UPLOAD_PAGE.length), 'X-Upload-Ticket': upload.ticket },
  }),
  'PUT /api/admin/uploads/:id/objects/labels/:segmentation/:name': async () => ({
    cookie: adminCookie,
    path: `/api/admin/uploads/${upload.id}/objects/labels/${upload.segmentation}/page-000.png`,
    body: UPLOAD_PAGE,
    headers: { 'Content-Type': 'image/png', 'Content-Length': String(UPLOAD_PAGE.length), 'X-Upload-Ticket': upload.ticket },
  }),
  'POST /api/admin/uploads/:id/complete': async () => ({
    cookie: adminCookie,
    path: `/api/admin/uploads/${upload.id}/complete`,
    headers: { 'X-Upload-Ticket': upload.ticket },
  }),
  'DELETE /api/admin/uploads/:id': async () => {
    // An unfinished upload of another study (a completed one is a dataset, deleted as one).
    const other = await call('POST', '/api/admin/uploads', {
      cookie: adminCookie,
      body: { title: 'Abandoned', manifest: { ...(await uploadManifest()), modality: 'MR' } },
    });
    return { cookie: adminCookie, path: `/api/admin/uploads/${(await other.json<{ upload: { id: string } }>()).upload.id}` };
  },
  'POST /api/admin/groups': async () => ({
    cookie: adminCookie,
    body: {
      members: [
        { datasetId: dataset.id, label: 'CT 2025-03', date: '2025-03-14' },
        { datasetId: (await addDataset('Contract prior')).id, label: 'CT 2024-10', date: '2024-10-01' },
      ],
    },
  }),
  'GET /api/admin/groups': async () => ({ cookie: adminCookie }),
  'GET /api/datasets/:id/group': async () => ({ cookie: clinicianCookie }),
  'PUT /api/admin/groups/:id': async () => {
    const { groups } = await (await call('GET', '/api/admin/groups', { cookie: adminCookie })).json<{
      groups: Array<{ id: string; members: Array<{ datasetId: string; label: string; date: string }> }>;
    }>();
    const made = groups[0]!;
    return {
      cookie: adminCookie,
      path: `/api/admin/groups/${made.id}`,
      body: { members: made.members.map((m) => ({ ...m, label: `${m.label} (checked)` })) },
    };
  },
  'DELETE /api/admin/groups/:id': async () => {
    const made = await call('POST', '/api/admin/groups', {
      cookie: adminCookie,
      body: {
        members: [
          { datasetId: (await addDataset('Contract group A')).id, label: 'A', date: '2020-01-01' },
          { datasetId: (await addDataset('Contract group B')).id, label: 'B', date: '2021-01-01' },
        ],
      },
    });
    return { cookie: adminCookie, path: `/api/admin/groups/${(await made.json<{ group: { id: string } }>()).group.id}` };
  },
  'GET /api/admin/audit': async () => ({ cookie: adminCookie }),
  'GET /api/admin/audit.csv': async () => ({ cookie: adminCookie, path: '/api/admin/audit.csv?action=user.create' }),
  'POST /api/session/password': async () => ({
    cookie: await sessionCookie(changer),
    body: { current: PASSWORD, next: 'a much longer new passphrase 2026' },
  }),
  'DELETE /api/session': async () => ({ cookie: clinicianCookie }),
};

/** The admin's TOTP secret (base32), for the recovery-code regeneration. */
const ADMIN_SECRET = 'JBSWY3DPEHPK3PXPJBSWY3DPEHPK3PXP';
let target: TestUser;
let changer: TestUser;
let enrolling: TestUser;
let enrollingCookie: string;
let enrolSecret: string;
let registered: string;
const markId = crypto.randomUUID();
const UPLOAD_PAGE = 'a montage page, as ASCII bytes';
let upload: { id: string; ticket: string; segmentation: string };
const uploadPageDigest = async () =>
  Array.from(new Uint8Array(await crypto.subtle.digest('SHA-256', new TextEncoder().encode(UPLOAD_PAGE))), (b) =>
    b.toString(16).padStart(2, '0'),
  ).join('');
/** A one-page manifest naming UPLOAD_PAGE with its real size and SHA-256. */
async function uploadManifest() {
  const manifest = testManifest(UPLOAD_PAGE.length);
  manifest.pages[0]!.sha256 = await uploadPageDigest();
  return manifest;
}
/** A segmentation of it whose one label page is UPLOAD_PAGE too. */
async function uploadSegmentation() {
  const manifest = testSegmentationManifest(UPLOAD_PAGE.length);
  manifest.pages[0]!.sha256 = await uploadPageDigest();
  return manifest;
}

beforeAll(async () => {
  admin = await addUser('admin', { totpSecret: ADMIN_SECRET });
  clinician = await addUser('clinician');
  target = await addUser('viewer');
  changer = await addUser('clinician');
  enrolling = await addUser('clinician');
  dataset = await addDataset('Contract study');
  segmentationId = (await addSegmentation(dataset)).id;
  await grant(clinician, dataset.id);
  adminCookie = await sessionCookie(admin);
  clinicianCookie = await sessionCookie(clinician);
});

function concretePath(route: RouteSpec): string {
  return route.path.replace(':id', dataset.id);
}

/**
 * The route's refusals, read from its table entry: called as the happy call is (so whatever it
 * checks before the body passes) but with a body that is not an object, or a query whose every
 * field is not a number, it answers 400 with the route's own refusal and changes nothing.
 */
async function refusalProblems(name: string, route: RouteSpec, spec: Call): Promise<string[]> {
  const path = spec.path ?? concretePath(route);
  const problems: string[] = [];
  const expectRefused = async (
    what: string,
    response: Response,
    check: (error: { code: string; message: string; fields?: object }) => boolean,
  ) => {
    const text = await response.text();
    const parsed = ErrorAnswer.safeParse(JSON.parse(text || 'null'));
    if (response.status !== 400 || !parsed.success || !check(parsed.data.error))
      problems.push(`${name}, ${what}: ${response.status} ${text}`);
  };
  if (route.body && route.body !== 'bytes') {
    const response = await call(route.method, path, { ...spec, body: [] });
    await expectRefused(
      'a body that is not an object',
      response,
      (e) => e.code === 'invalid_request' && Object.keys(e.fields ?? {}).length > 0,
    );
  }
  if (route.query) {
    const keys = Object.keys((route.query.schema as unknown as z.ZodObject).shape);
    const query = keys.map((k) => `${k}=not-a-number`).join('&');
    const response = await call(route.method, `${path.split('?')[0]}?${query}`, spec);
    await expectRefused('a query it cannot read', response, (e) => e.code === 'invalid_request' && e.message === route.query!.refusal);
  }
  return problems;
}

describe('API answers follow the shared contracts', () => {
  it('declares an answer for every route, and this test calls each one', () => {
    expect(ROUTES.every((r) => typeof r.answer === 'string' || typeof (r.answer as z.ZodType).safeParse === 'function')).toBe(true);
    expect(
      ROUTES.filter((r) => r.query)
        .map((r) => `${r.method} ${r.path}`)
        .sort(),
    ).toEqual(['GET /api/datasets/:id/feedback', 'GET /api/datasets/:id/marks']);
    expect(Object.keys(HAPPY).sort()).toEqual(ROUTES.map((r) => `${r.method} ${r.path}`).sort());
  });

  it('answers every route with a body its schema parses (and the right kind of body otherwise), after refusing a request its schemas do not pass', {
    timeout: 120_000,
  }, async () => {
    const problems: string[] = [];
    for (const [name, make] of Object.entries(HAPPY)) {
      const route = ROUTES.find((r) => `${r.method} ${r.path}` === name)!;
      const spec = await make();
      // The table records the requests too: a route called with a body names that body's schema.
      if (spec.body !== undefined && !route.body) problems.push(`${name}: takes a body its table entry does not name`);
      problems.push(...(await refusalProblems(name, route, spec)));
      const response = await call(route.method, spec.path ?? concretePath(route), spec);
      if (route.answer === 'socket') {
        if (response.status !== 101 || !response.webSocket) problems.push(`${name}: expected a WebSocket upgrade, got ${response.status}`);
        response.webSocket?.accept();
        response.webSocket?.close(1000, 'done');
        continue;
      }
      if (response.status >= 300) {
        problems.push(`${name}: ${response.status} ${await response.text()}`);
        continue;
      }
      if (route.answer === 'empty') {
        if (response.status !== 204 || (await response.text()) !== '') problems.push(`${name}: expected an empty 204`);
      } else if (route.answer === 'csv') {
        if (!response.headers.get('Content-Type')?.startsWith('text/csv')) problems.push(`${name}: not CSV`);
      } else if (route.answer === 'bytes') {
        if ((await response.arrayBuffer()).byteLength === 0) problems.push(`${name}: no bytes`);
      } else {
        const body: unknown = await response.json();
        const parsed = route.answer.safeParse(body);
        if (!parsed.success) problems.push(`${name}: ${parsed.error.message}`);
        // What later steps need from earlier answers.
        if (name === 'POST /api/session/totp') {
          enrolSecret = TotpStartAnswer.parse(body).secret;
          enrollingCookie = spec.cookie!;
        }
        if (name === 'POST /api/datasets/:id/feedback') entryId = FeedbackCreatedAnswer.parse(body).entry.id;
        if (name === 'POST /api/admin/datasets') registered = (body as { dataset: { id: string } }).dataset.id;
        if (name === 'POST /api/admin/uploads')
          upload = {
            id: (body as { upload: { id: string } }).upload.id,
            ticket: (body as { ticket: string }).ticket,
            segmentation: (body as { upload: { segmentations: Array<{ id: string }> } }).upload.segmentations[0]!.id,
          };
      }
    }
    expect(problems).toEqual([]);
  });

  it('answers failures with the one error envelope', async () => {
    const failures = [
      await call('GET', '/api/session'),
      await call('POST', '/api/session', { body: { username: admin.username, password: 'wrong password entirely' } }),
      await call('POST', '/api/session', { body: { username: '' } }),
      await call('GET', `/api/datasets/${crypto.randomUUID()}`, { cookie: await sessionCookie(clinician) }),
      await call('GET', '/api/nowhere'),
    ];
    for (const response of failures) {
      expect(response.status).toBeGreaterThanOrEqual(400);
      expect(ErrorAnswer.safeParse(await response.json()).success).toBe(true);
    }
  });

  it('sends only what the schema names: a viewer gets no email or phone, no user gets a hash', async () => {
    const viewer = await addUser('viewer');
    await grant(viewer, dataset.id);
    const submitted = await call('POST', `/api/datasets/${dataset.id}/feedback`, {
      ...(await HAPPY['POST /api/datasets/:id/feedback']!()),
      cookie: await sessionCookie(clinician),
    });
    expect(submitted.status).toBe(201);
    const me = await (await call('GET', '/api/session', { cookie: await sessionCookie(viewer) })).text();
    expect(me).not.toMatch(/pbkdf2|password_hash|totp_secret/);
    const page = await (await call('GET', `/api/datasets/${dataset.id}/feedback`, { cookie: await sessionCookie(viewer) })).text();
    expect(page).not.toMatch(/ada@example\.org|555 01 02/);
    const detail = await (await call('GET', `/api/datasets/${dataset.id}`, { cookie: await sessionCookie(viewer) })).text();
    expect(detail).not.toContain('object_prefix');
    expect(detail).not.toMatch(/"datasets\/[0-9a-f]+"/);
  });

  it('refuses to register a manifest the contract does not accept', async () => {
    const prefix = `datasets/${crypto.randomUUID().replaceAll('-', '')}`;
    const broken = { ...testManifest(100), pages: [{ ...testManifest(100).pages[0]!, sliceCount: 1 }] };
    await env.MONTAGES.put(`${prefix}/manifest.json`, JSON.stringify(broken));
    const response = await call('POST', '/api/admin/datasets', { cookie: adminCookie, body: { title: 'Broken', objectPrefix: prefix } });
    expect(response.status).toBe(400);
    expect((await response.json<{ error: { fields: Record<string, string> } }>()).error.fields['objectPrefix']).toMatch(
      /not a Tessera montage manifest/,
    );
  });
});
