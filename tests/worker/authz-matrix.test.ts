import { env } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import { app } from '../../worker/src/index';
import { ROUTES } from '../../worker/src/auth/policy';
import { addDataset, addSegmentation, addUser, call, grant, sessionCookie, type TestUser } from './helpers';

/**
 * The expected access of every route, written out by hand. The route list itself comes from the
 * router (app.routes): a route added without an entry here fails the first test.
 *  public     anyone
 *  signed-in  any enabled user with a live session
 *  viewer     viewer, clinician or admin
 *  grant      viewer or above with a grant on the dataset (admins need none); others get 404
 *  grant+     clinician or above with a grant: viewers get 403 (role), ungranted clinicians 404
 *  admin      admins only
 *  signature  only with a valid signed URL (none is sent here: everyone gets 403)
 */
const EXPECTED: Record<string, 'public' | 'signed-in' | 'viewer' | 'grant' | 'grant+' | 'admin' | 'signature'> = {
  'GET /api/health': 'public',
  'GET /admin': 'public',
  'GET /admin/': 'public',
  'GET /api/admin/pacs': 'admin',
  'POST /api/session': 'public',
  'GET /api/session': 'signed-in',
  'DELETE /api/session': 'signed-in',
  'POST /api/session/password': 'signed-in',
  'POST /api/session/totp': 'signed-in',
  'POST /api/session/totp/confirm': 'signed-in',
  'POST /api/invites/accept': 'public',
  'PATCH /api/profile': 'viewer',
  'GET /api/profile/sessions': 'viewer',
  'DELETE /api/profile/sessions': 'viewer',
  'POST /api/profile/recovery-codes': 'viewer',
  'GET /api/datasets': 'viewer',
  'GET /api/datasets/:id': 'grant',
  'GET /api/datasets/:id/feedback': 'grant',
  'POST /api/datasets/:id/feedback': 'grant+',
  'GET /api/datasets/:id/feedback.csv': 'grant',
  'GET /api/datasets/:id/feedback/summary': 'grant',
  'DELETE /api/datasets/:id/feedback/:entry': 'admin',
  'GET /api/datasets/:id/marks': 'grant',
  'POST /api/datasets/:id/marks': 'grant+',
  'PATCH /api/datasets/:id/marks/:mark': 'grant+',
  'DELETE /api/datasets/:id/marks/:mark': 'grant+',
  'GET /api/datasets/:id/marks.csv': 'grant',
  'GET /api/datasets/:id/verdicts': 'grant',
  'GET /api/datasets/:id/segmentations': 'grant',
  'GET /api/datasets/:id/verdicts.csv': 'grant',
  'PUT /api/datasets/:id/segmentations/:segmentation/segments/:value/verdict': 'grant+',
  'DELETE /api/datasets/:id/segmentations/:segmentation/segments/:value/verdict': 'grant+',
  'GET /api/datasets/:id/room': 'grant',
  'GET /montages/:id/:file': 'signature',
  'GET /montages/:id/labels/:segmentation/:file': 'signature',
  'GET /api/admin/users': 'admin',
  'POST /api/admin/users': 'admin',
  'GET /api/admin/users/:id': 'admin',
  'PATCH /api/admin/users/:id': 'admin',
  'POST /api/admin/users/:id/password': 'admin',
  'POST /api/admin/users/:id/totp-reset': 'admin',
  'DELETE /api/admin/users/:id/sessions': 'admin',
  'POST /api/admin/users/:id/invite': 'admin',
  'GET /api/admin/grants': 'admin',
  'POST /api/admin/grants': 'admin',
  'DELETE /api/admin/grants': 'admin',
  'GET /api/admin/datasets': 'admin',
  'POST /api/admin/datasets': 'admin',
  'GET /api/admin/datasets/:id': 'admin',
  'PATCH /api/admin/datasets/:id': 'admin',
  'DELETE /api/admin/datasets/:id': 'admin',
  'POST /api/admin/uploads': 'admin',
  'GET /api/admin/uploads/:id': 'admin',
  'PUT /api/admin/uploads/:id/objects/:name': 'admin',
  'PUT /api/admin/uploads/:id/objects/labels/:segmentation/:name': 'admin',
  'POST /api/admin/uploads/:id/complete': 'admin',
  'DELETE /api/admin/uploads/:id': 'admin',
  'GET /api/admin/groups': 'admin',
  'POST /api/admin/groups': 'admin',
  'PUT /api/admin/groups/:id': 'admin',
  'DELETE /api/admin/groups/:id': 'admin',
  'GET /api/datasets/:id/group': 'grant',
  'GET /api/admin/audit': 'admin',
  'GET /api/admin/audit.csv': 'admin',
};

type Subject = 'anonymous' | 'viewer+grant' | 'viewer' | 'clinician+grant' | 'clinician' | 'admin' | 'disabled' | 'expired';
const SUBJECTS: Subject[] = ['anonymous', 'viewer+grant', 'viewer', 'clinician+grant', 'clinician', 'admin', 'disabled', 'expired'];

/** What a subject must get for a class of route: 'pass' means the policy let it through (any other status). */
function expectedOutcome(access: (typeof EXPECTED)[string], subject: Subject): 401 | 403 | 404 | 'pass' {
  const signedIn = !['anonymous', 'disabled', 'expired'].includes(subject);
  if (access === 'public') return 'pass';
  if (access === 'signature') return 403;
  if (!signedIn) return 401;
  if (access === 'signed-in' || access === 'viewer') return 'pass';
  if (access === 'grant') return subject === 'viewer' || subject === 'clinician' ? 404 : 'pass';
  if (access === 'grant+') return subject === 'viewer' || subject === 'viewer+grant' ? 403 : subject === 'clinician' ? 404 : 'pass';
  return subject === 'admin' ? 'pass' : 403;
}

const routerRoutes = () => [...new Set(app.routes.filter((r) => r.method !== 'ALL').map((r) => `${r.method} ${r.path}`))].sort();

let users: Record<Exclude<Subject, 'anonymous'>, TestUser>;
let dataset: { id: string; prefix: string };
let segmentation: { id: string };
let victim: TestUser;

beforeAll(async () => {
  dataset = await addDataset('Matrix study');
  segmentation = await addSegmentation(dataset);
  users = {
    'viewer+grant': await addUser('viewer'),
    viewer: await addUser('viewer'),
    'clinician+grant': await addUser('clinician'),
    clinician: await addUser('clinician'),
    admin: await addUser('admin'),
    disabled: await addUser('clinician'),
    expired: await addUser('clinician'),
  };
  await grant(users['viewer+grant'], dataset.id);
  await grant(users['clinician+grant'], dataset.id);
  await grant(users.disabled, dataset.id);
  await grant(users.expired, dataset.id);
  victim = await addUser('viewer');
});

/** A fresh cookie per request, so a route that ends sessions cannot disturb the next check. */
async function cookieFor(subject: Subject): Promise<string | undefined> {
  if (subject === 'anonymous') return undefined;
  const user = users[subject];
  const cookie = await sessionCookie(user);
  if (subject === 'disabled') await env.DB.prepare('UPDATE users SET disabled = 1 WHERE id = ?').bind(user.id).run();
  if (subject === 'expired') await env.DB.prepare('UPDATE sessions SET last_seen_at = 0 WHERE user_id = ?').bind(user.id).run();
  return cookie;
}

/** A fresh mark on the matrix dataset, authored by the subject where it may make one (else by a granted clinician). */
async function markOf(subject: Subject): Promise<string> {
  const author = subject === 'admin' || subject === 'clinician+grant' ? users[subject] : users['clinician+grant'];
  const id = crypto.randomUUID();
  await env.DB.prepare(
    "INSERT INTO marks (id, dataset_id, user_id, kind, points, colour, created_at, updated_at) VALUES (?, ?, ?, 'point', '[[0,0,0]]', '#ffffff', 0, 0)",
  )
    .bind(id, dataset.id, author.id)
    .run();
  return id;
}

/** A verdict on segment 1 of the matrix segmentation by the subject (a no-op for those who have no account). */
async function verdictOf(subject: Subject): Promise<void> {
  if (subject === 'anonymous') return;
  await env.DB.prepare(
    "INSERT OR IGNORE INTO segment_verdicts (id, dataset_id, segmentation_id, segment_value, user_id, verdict, created_at, updated_at) VALUES (?, ?, ?, 1, ?, 'accept', 0, 0)",
  )
    .bind(crypto.randomUUID(), dataset.id, segmentation.id, users[subject].id)
    .run();
}

/** A concrete path: dataset routes use the real dataset; admin :id routes a harmless target. */
function concrete(route: string): string {
  const [, path] = route.split(' ') as [string, string];
  if (path.startsWith('/api/datasets/'))
    return path
      .replace(':id', dataset.id)
      .replace(':entry', '00000000-0000-4000-8000-00000000beef')
      .replace(':segmentation', segmentation.id)
      .replace(':value', '1');
  if (path.startsWith('/montages/'))
    return path.replace(':id', dataset.id).replace(':segmentation', segmentation.id).replace(':file', 'page-000.png');
  if (path.startsWith('/api/admin/users/')) return path.replace(':id', victim.id);
  return path.replace(':id', '00000000-0000-4000-8000-00000000dead');
}

describe('authorisation matrix', () => {
  it('has an expected entry for every route the router knows, and a policy for each', () => {
    expect(routerRoutes()).toEqual(Object.keys(EXPECTED).sort());
    expect(ROUTES.map((r) => `${r.method} ${r.path}`).sort()).toEqual(Object.keys(EXPECTED).sort());
  });

  // About 250 requests, each with a session made for it: seconds on a quiet machine, much longer on a busy one.
  it('gives every subject exactly the expected answer on every route and method: 0 mismatches', { timeout: 180_000 }, async () => {
    const mismatches: string[] = [];
    let checked = 0;
    for (const route of routerRoutes()) {
      const [method] = route.split(' ') as [string];
      for (const subject of SUBJECTS) {
        const cookie = await cookieFor(subject);
        // A mark route gets a mark of this subject's own (or a granted clinician's), made for this request.
        const path = route.includes(':mark') ? concrete(route).replace(':mark', await markOf(subject)) : concrete(route);
        // Withdrawing a verdict: one of this subject's own to withdraw, where it may have one.
        if (route.startsWith('DELETE') && route.endsWith('/verdict')) await verdictOf(subject);
        const response = await call(method, path, { ...(cookie ? { cookie } : {}), ...(method === 'GET' ? {} : { body: {} }) });
        await response.arrayBuffer();
        const want = expectedOutcome(EXPECTED[route]!, subject);
        const ok =
          want === 'pass'
            ? ![401, 403].includes(response.status) && !(EXPECTED[route]!.startsWith('grant') && response.status === 404)
            : response.status === want;
        if (!ok) mismatches.push(`${route} as ${subject}: got ${response.status}, expected ${want}`);
        checked++;
      }
      await env.DB.prepare('UPDATE users SET disabled = 0').run();
    }
    expect(mismatches).toEqual([]);
    expect(checked).toBe(Object.keys(EXPECTED).length * SUBJECTS.length);
  });
});

describe('object-level access', () => {
  it('lists only the datasets granted, and never leaks another one', async () => {
    const other = await addDataset('Someone else’s study');
    const response = await call('GET', '/api/datasets', { cookie: await sessionCookie(users['viewer+grant']) });
    const { datasets } = await response.json<{ datasets: Array<{ id: string }> }>();
    expect(datasets.map((d) => d.id)).toEqual([dataset.id]);
    const text = JSON.stringify(datasets);
    expect(text).not.toContain(other.id);
    expect(text).not.toContain('datasets/');
    const direct = await call('GET', `/api/datasets/${other.id}`, { cookie: await sessionCookie(users['viewer+grant']) });
    const missing = await call('GET', '/api/datasets/00000000-0000-4000-8000-000000000000', {
      cookie: await sessionCookie(users['viewer+grant']),
    });
    expect(direct.status).toBe(404);
    expect(await direct.text()).toBe(await missing.text());
  });

  it('shows no user record, hash or secret to non-admins', async () => {
    const cookie = await sessionCookie(users['clinician+grant']);
    const me = await (await call('GET', '/api/session', { cookie })).text();
    expect(me).not.toMatch(/pbkdf2|totp_secret|password_hash/);
    expect((await call('GET', `/api/admin/users/${victim.id}`, { cookie })).status).toBe(403);
  });
});

describe('patient groups', () => {
  const group = async (members: Array<{ datasetId: string; label: string; date: string }>, method = 'POST', path = '/api/admin/groups') =>
    call(method, path, { cookie: await sessionCookie(users.admin), body: { members } });
  const seen = async (subject: 'viewer+grant' | 'clinician+grant', id = dataset.id) => {
    const response = await call('GET', `/api/datasets/${id}/group`, { cookie: await sessionCookie(users[subject]) });
    return { status: response.status, text: await response.text() };
  };

  it('shows a reader only the members of their dataset’s group they hold a grant on: a prior without one, not even its title', async () => {
    const prior = await addDataset('Prior CT of the matrix patient');
    const older = await addDataset('Oldest MR of the matrix patient');
    const made = await group([
      { datasetId: dataset.id, label: 'CT 2025-03', date: '2025-03-14' },
      { datasetId: prior.id, label: 'CT 2024-11', date: '2024-11-02' },
      { datasetId: older.id, label: 'MR 2023-06', date: '2023-06-30' },
    ]);
    expect(made.status).toBe(201);
    const { group: created } = await made.json<{ group: { id: string; members: Array<{ datasetId: string }> } }>();
    // The admin's order: by the study dates they gave, oldest first.
    expect(created.members.map((m) => m.datasetId)).toEqual([older.id, prior.id, dataset.id]);
    const alone = await seen('viewer+grant');
    expect(alone.status).toBe(200);
    expect(JSON.parse(alone.text)).toEqual({
      members: [{ datasetId: dataset.id, title: 'Matrix study', modality: 'CT', label: 'CT 2025-03', date: '2025-03-14', current: true }],
    });
    for (const hidden of [prior.id, older.id, 'Prior CT', 'Oldest MR', 'CT 2024-11', '2023-06']) expect(alone.text).not.toContain(hidden);
    // The prior itself answers as a dataset that does not exist.
    const direct = await call('GET', `/api/datasets/${prior.id}/group`, { cookie: await sessionCookie(users['viewer+grant']) });
    expect(direct.status).toBe(404);
    // Granted the prior, the reader sees it beside today's study (the oldest still hidden).
    await grant(users['viewer+grant'], prior.id);
    const both = JSON.parse((await seen('viewer+grant')).text) as { members: Array<{ datasetId: string; current: boolean }> };
    expect(both.members.map((m) => [m.datasetId, m.current])).toEqual([
      [prior.id, false],
      [dataset.id, true],
    ]);
    // Another reader's grants are their own.
    expect(JSON.parse((await seen('clinician+grant')).text).members).toHaveLength(1);
    // A deleted dataset leaves the group; the group ends with a clear answer, its datasets stay.
    const deleted = await call('DELETE', `/api/admin/datasets/${older.id}`, { cookie: await sessionCookie(users.admin) });
    expect(deleted.status).toBe(200);
    const listed = await (await call('GET', '/api/admin/groups', { cookie: await sessionCookie(users.admin) })).json<{
      groups: Array<{ id: string; members: unknown[] }>;
    }>();
    expect(listed.groups.find((g) => g.id === created.id)!.members).toHaveLength(2);
    const ended = await call('DELETE', `/api/admin/groups/${created.id}`, { cookie: await sessionCookie(users.admin) });
    expect(ended.status).toBe(200);
    expect(JSON.parse((await seen('viewer+grant')).text)).toEqual({ members: [] });
    expect((await call('GET', `/api/datasets/${prior.id}`, { cookie: await sessionCookie(users['viewer+grant']) })).status).toBe(200);
    const actions = await env.DB.prepare("SELECT action FROM audit_log WHERE target = ? AND action LIKE 'group.%' ORDER BY rowid")
      .bind(created.id)
      .all<{ action: string }>();
    expect(actions.results.map((r) => r.action)).toEqual(['group.create', 'group.delete']);
  });

  it('refuses a group that is not one, with a clear reason, and changes nothing', async () => {
    const a = await addDataset('Group refusals A');
    const b = await addDataset('Group refusals B');
    const c = await addDataset('Group refusals C');
    const member = (datasetId: string, label: string, date = '2025-01-02') => ({ datasetId, label, date });
    const refusals: Array<[Array<ReturnType<typeof member>>, number, RegExp]> = [
      [[member(a.id, 'CT 1')], 400, /at least two/],
      [[member(a.id, 'CT 1'), member(a.id, 'CT 2')], 400, /named twice/],
      [[member(a.id, 'CT'), member(b.id, 'CT')], 400, /same label/],
      [[member(a.id, 'CT 1', '2025-02-30'), member(b.id, 'CT 2')], 400, /calendar date/],
      [[member(a.id, 'CT 1', '03/2025'), member(b.id, 'CT 2')], 400, /YYYY-MM-DD/],
      [[member(a.id, 'CT 1'), member('00000000-0000-4000-8000-00000000cafe', 'CT 2')], 400, /No dataset with the id/],
      [[member(a.id, ' '), member(b.id, 'CT 2')], 400, /a label/],
    ];
    for (const [members, status, reason] of refusals) {
      const response = await group(members);
      expect(response.status, JSON.stringify(members)).toBe(status);
      expect(await response.text()).toMatch(reason);
    }
    expect((await group([member(a.id, 'CT 1'), member(b.id, 'CT 2')])).status).toBe(201);
    const taken = await group([member(b.id, 'CT 2'), member(c.id, 'CT 3')]);
    expect(taken.status).toBe(409);
    expect(await taken.text()).toContain('“Group refusals B” is already in another patient group.');
    const missing = await group([member(b.id, 'x'), member(c.id, 'y')], 'PUT', '/api/admin/groups/00000000-0000-4000-8000-00000000f00d');
    expect(missing.status).toBe(404);
    const rows = await env.DB.prepare('SELECT COUNT(*) AS n FROM patient_group_members WHERE dataset_id IN (?, ?, ?)')
      .bind(a.id, b.id, c.id)
      .first<{ n: number }>();
    expect(rows!.n).toBe(2);
  });

  it('replaces a group’s members and labels as the admin edits them', async () => {
    const a = await addDataset('Edited group A');
    const b = await addDataset('Edited group B');
    const c = await addDataset('Edited group C');
    const made = await (
      await group([
        { datasetId: a.id, label: 'CT 2020', date: '2020-01-01' },
        { datasetId: b.id, label: 'CT 2021', date: '2021-01-01' },
      ])
    ).json<{ group: { id: string } }>();
    const edited = await group(
      [
        { datasetId: a.id, label: 'CT 2020-01', date: '2020-01-01' },
        { datasetId: c.id, label: 'CT 2019', date: '2019-05-05' },
      ],
      'PUT',
      `/api/admin/groups/${made.group.id}`,
    );
    expect(edited.status).toBe(200);
    const { group: after } = await edited.json<{ group: { members: Array<{ datasetId: string; label: string }> } }>();
    expect(after.members.map((m) => [m.datasetId, m.label])).toEqual([
      [c.id, 'CT 2019'],
      [a.id, 'CT 2020-01'],
    ]);
    // b left the group, and may join another.
    expect(
      (
        await group([
          { datasetId: b.id, label: 'x', date: '2022-02-02' },
          { datasetId: dataset.id, label: 'y', date: '2022-02-03' },
        ])
      ).status,
    ).toBe(201);
  });
});
