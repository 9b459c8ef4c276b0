import { env } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import { addDataset, addUser, call, grant, sessionCookie, TEST_VIEW as VIEW, type TestUser } from './helpers';

const entry = (over: Record<string, unknown> = {}) => ({
  name: 'Dr Ada Lovelace',
  email: 'ada@example.org',
  phone: '+41 21 555 01 02',
  quality: 80,
  feature: 65,
  comments: 'Clear cortical margins.',
  view: VIEW,
  ...over,
});

let dataset: { id: string };
let clinician: TestUser;
let other: TestUser;
let viewer: TestUser;
let admin: TestUser;
let cookies: Record<'clinician' | 'other' | 'viewer' | 'admin', string>;
let keyCounter = 0;
const newKey = () => `key-${Date.now()}-${++keyCounter}-abcdef`;

const post = (cookie: string, body: unknown, key: string | null = newKey(), id = dataset.id) =>
  call('POST', `/api/datasets/${id}/feedback`, { cookie, body, ...(key === null ? {} : { headers: { 'Idempotency-Key': key } }) });
const count = async (id = dataset.id) =>
  (await env.DB.prepare('SELECT count(*) AS n FROM feedback WHERE dataset_id = ?').bind(id).first<{ n: number }>())!.n;

beforeAll(async () => {
  dataset = await addDataset('Feedback study');
  clinician = await addUser('clinician');
  other = await addUser('clinician');
  viewer = await addUser('viewer');
  admin = await addUser('admin');
  for (const u of [clinician, other, viewer]) await grant(u, dataset.id);
  cookies = {
    clinician: await sessionCookie(clinician),
    other: await sessionCookie(other),
    viewer: await sessionCookie(viewer),
    admin: await sessionCookie(admin),
  };
});

describe('submitting feedback', () => {
  it('stores an entry with its view and answers 201 with it', async () => {
    const before = await count();
    const response = await post(cookies.clinician, entry());
    expect(response.status).toBe(201);
    const { entry: saved, replayed } = await response.json<{ entry: Record<string, unknown>; replayed: boolean }>();
    expect(replayed).toBe(false);
    expect(saved).toMatchObject({ name: 'Dr Ada Lovelace', email: 'ada@example.org', quality: 80, feature: 65, view: VIEW, mine: true });
    expect(await count()).toBe(before + 1);
    const row = await env.DB.prepare('SELECT user_id, view_state FROM feedback WHERE id = ?')
      .bind(saved['id'])
      .first<{ user_id: string; view_state: string }>();
    expect(row).toEqual({ user_id: clinician.id, view_state: VIEW });
  });

  it('makes one row of a double submit, a retry and ten concurrent twins', async () => {
    const before = await count();
    const key = newKey();
    const first = await post(cookies.clinician, entry({ comments: 'twice' }), key);
    const again = await post(cookies.clinician, entry({ comments: 'twice' }), key);
    expect([first.status, again.status]).toEqual([201, 200]);
    const a = await first.json<{ entry: { id: string } }>();
    const b = await again.json<{ entry: { id: string }; replayed: boolean }>();
    expect(b).toMatchObject({ replayed: true, entry: { id: a.entry.id } });
    const racing = newKey();
    const answers = await Promise.all(Array.from({ length: 10 }, () => post(cookies.clinician, entry({ comments: 'race' }), racing)));
    const statuses = answers.map((r) => r.status).sort();
    expect(statuses.filter((s) => s === 201)).toHaveLength(1);
    expect(statuses.filter((s) => s === 200)).toHaveLength(9);
    expect(await count()).toBe(before + 2);
  });

  it('refuses a key its user reused for a different entry, without showing the first', async () => {
    const key = newKey();
    expect((await post(cookies.clinician, entry(), key)).status).toBe(201);
    const changed = await post(cookies.clinician, entry({ quality: 10 }), key);
    expect(changed.status).toBe(409);
    const text = await changed.text();
    expect(text).toContain('idempotency_conflict');
    expect(text).not.toContain('ada@example.org');
  });

  it('scopes keys to their user: another user sending the same key makes an entry of their own, and learns nothing of the first', async () => {
    const key = newKey();
    const before = await count();
    const first = await post(cookies.clinician, entry(), key);
    expect(first.status).toBe(201);
    const theirs = await post(cookies.other, entry({ name: 'Dr Other', email: 'other@example.org' }), key);
    expect(theirs.status).toBe(201);
    const body = await theirs.json<{ entry: { name: string }; replayed: boolean }>();
    expect(body).toMatchObject({ entry: { name: 'Dr Other' }, replayed: false });
    expect(await count()).toBe(before + 2);
    // Each user's retry still finds their own entry.
    const retry = await post(cookies.clinician, entry(), key);
    expect(retry.status).toBe(200);
    expect((await retry.json<{ entry: { id: string } }>()).entry.id).toBe((await first.json<{ entry: { id: string } }>()).entry.id);
  });

  it('names the submitting account on every entry, in the list and the CSV, whatever name was typed', async () => {
    const comment = `Impersonation check ${Date.now()}`;
    expect((await post(cookies.other, entry({ name: clinician.username, comments: comment }))).status).toBe(201);
    for (const cookie of [cookies.clinician, cookies.viewer]) {
      const page = await (await call('GET', `/api/datasets/${dataset.id}/feedback?after=0&limit=500`, { cookie })).json<{
        entries: Array<{ comments: string; name: string; account: string | null }>;
      }>();
      const mine = page.entries.find((e) => e.comments === comment)!;
      expect(mine).toMatchObject({ name: clinician.username, account: other.username });
    }
    const csv = await (await call('GET', `/api/datasets/${dataset.id}/feedback.csv`, { cookie: cookies.viewer })).text();
    expect(csv.split('\r\n')[0]).toMatch(/^"?time \(UTC\)"?,"?account"?,"?name"?/);
    const line = csv.split('\r\n').find((l) => l.includes(comment))!;
    expect(line).toContain(`${other.username}`);
  });

  it('audits each submission (not its replays) and every CSV export that carries contact details', async () => {
    const actions = async (userId: string, action: string) =>
      (await env.DB.prepare('SELECT count(*) AS n FROM audit_log WHERE actor_id = ? AND action = ?')
        .bind(userId, action)
        .first<{ n: number }>())!.n;
    const submitted = await actions(other.id, 'feedback.submit');
    const key = newKey();
    expect((await post(cookies.other, entry(), key)).status).toBe(201);
    expect((await post(cookies.other, entry(), key)).status).toBe(200);
    expect(await actions(other.id, 'feedback.submit')).toBe(submitted + 1);
    const exported = await actions(clinician.id, 'feedback.export_contacts');
    await call('GET', `/api/datasets/${dataset.id}/feedback.csv`, { cookie: cookies.clinician });
    expect(await actions(clinician.id, 'feedback.export_contacts')).toBe(exported + 1);
    // A viewer's CSV has no contact details, and is not recorded as such.
    await call('GET', `/api/datasets/${dataset.id}/feedback.csv`, { cookie: cookies.viewer });
    expect(await actions(viewer.id, 'feedback.export_contacts')).toBe(0);
  });

  it('needs an idempotency key of a safe shape', async () => {
    for (const key of [null, '', 'short', 'has space in it', 'x'.repeat(129), 'semi;colon;key']) {
      const response = await post(cookies.clinician, entry(), key);
      expect(response.status, String(key)).toBe(400);
      expect((await response.json<{ error: { code: string } }>()).error.code).toBe('idempotency_key_required');
    }
  });

  it('answers field errors at the field and stores nothing', async () => {
    const before = await count();
    const cases: Array<[Record<string, unknown>, string]> = [
      [{ name: '' }, 'name'],
      [{ name: '   ' }, 'name'],
      [{ name: 'a\u0000b' }, 'name'],
      [{ email: 'not-an-email' }, 'email'],
      [{ phone: 'call me' }, 'phone'],
      [{ quality: 0 }, 'quality'],
      [{ quality: 101 }, 'quality'],
      [{ quality: 50.5 }, 'quality'],
      [{ quality: '50' }, 'quality'],
      [{ feature: null }, 'feature'],
      [{ comments: 'x'.repeat(5001) }, 'comments'],
      [{ view: 'v=1&c=garbage' }, 'view'],
      [{ view: undefined }, 'view'],
    ];
    for (const [over, field] of cases) {
      const response = await post(cookies.clinician, entry(over));
      expect(response.status, JSON.stringify(over).slice(0, 60)).toBe(400);
      const { error } = await response.json<{ error: { code: string; fields: Record<string, string> } }>();
      expect(error.code).toBe('invalid_request');
      expect(Object.keys(error.fields)).toContain(field);
    }
    expect((await post(cookies.clinician, '{"name": ')).status).toBe(400);
    expect(await count()).toBe(before);
  });

  it('keeps script and formula text as plain data', async () => {
    const nasty = '<script>alert(1)</script> "quoted", =HYPERLINK("http://evil")';
    const response = await post(cookies.clinician, entry({ comments: nasty }));
    expect(response.status).toBe(201);
    const { entry: saved } = await response.json<{ entry: { comments: string } }>();
    expect(saved.comments).toBe(nasty);
    expect(response.headers.get('Content-Type')).toMatch(/^application\/json/);
  });

  it('lets a viewer read but not write, and nobody write to a dataset not granted', async () => {
    expect((await post(cookies.viewer, entry())).status).toBe(403);
    const hidden = await addDataset('Not shared');
    expect((await post(cookies.clinician, entry(), newKey(), hidden.id)).status).toBe(404);
    expect(await count(hidden.id)).toBe(0);
  });
});

describe('reading feedback', () => {
  it('pages after a cursor with no gaps or repeats, and reports the total', async () => {
    const fresh = await addDataset('Cursor study');
    await grant(clinician, fresh.id);
    for (let i = 1; i <= 7; i++) expect((await post(cookies.clinician, entry({ quality: i }), newKey(), fresh.id)).status).toBe(201);
    const seen: number[] = [];
    let cursor = 0;
    for (let guard = 0; guard < 10; guard++) {
      const page = await (
        await call('GET', `/api/datasets/${fresh.id}/feedback?after=${cursor}&limit=3`, { cookie: cookies.clinician })
      ).json<{ entries: Array<{ quality: number; seq: number }>; cursor: number; total: number; more: boolean }>();
      expect(page.total).toBe(7);
      seen.push(...page.entries.map((e) => e.quality));
      cursor = page.cursor;
      if (!page.more) break;
    }
    expect(seen).toEqual([1, 2, 3, 4, 5, 6, 7]);
    const after = await (await call('GET', `/api/datasets/${fresh.id}/feedback?after=${cursor}`, { cookie: cookies.clinician })).json<{
      entries: unknown[];
      cursor: number;
    }>();
    expect(after).toMatchObject({ entries: [], cursor });
    for (const bad of ['after=-1', 'after=abc', 'limit=0', 'limit=501'])
      expect((await call('GET', `/api/datasets/${fresh.id}/feedback?${bad}`, { cookie: cookies.clinician })).status).toBe(400);
  });

  it('shows viewers no email or phone, in the list or the CSV', async () => {
    const list = await (await call('GET', `/api/datasets/${dataset.id}/feedback`, { cookie: cookies.viewer })).text();
    expect(list).toContain('Dr Ada Lovelace');
    expect(list).not.toContain('ada@example.org');
    expect(list).not.toContain('555 01 02');
    expect(list).not.toMatch(/"email"|"phone"/);
    const csv = await (await call('GET', `/api/datasets/${dataset.id}/feedback.csv`, { cookie: cookies.viewer })).text();
    expect(csv).toContain('Dr Ada Lovelace');
    expect(csv).not.toContain('ada@example.org');
    expect(csv.split('\r\n')[0]).not.toMatch(/email|phone/);
    const asClinician = await (await call('GET', `/api/datasets/${dataset.id}/feedback`, { cookie: cookies.clinician })).text();
    expect(asClinician).toContain('ada@example.org');
  });

  it('exports CSV quoted, with formula cells neutralised and a link to each view', async () => {
    const response = await call('GET', `/api/datasets/${dataset.id}/feedback.csv`, { cookie: cookies.clinician });
    expect(response.status).toBe(200);
    expect(response.headers.get('Content-Type')).toBe('text/csv; charset=utf-8');
    expect(response.headers.get('Content-Disposition')).toBe(`attachment; filename="feedback-${dataset.id}.csv"`);
    const bytes = new Uint8Array(await response.arrayBuffer());
    expect([...bytes.slice(0, 3)]).toEqual([0xef, 0xbb, 0xbf]);
    const text = new TextDecoder().decode(bytes);
    expect(
      text.startsWith('"time (UTC)","account","name","email","phone","quality rank","feature rank","comments","view","marks cited"\r\n'),
    ).toBe(true);
    expect(text).toContain('"<script>alert(1)</script> ""quoted"", =HYPERLINK(""http://evil"")"');
    for (const formula of ['=1+2', '+SUM(A1)', '-2+3', '@cmd', '\t=tab']) {
      expect((await post(cookies.clinician, entry({ comments: formula, name: formula.trim() || 'x' }))).status).toBe(201);
    }
    const after = await (await call('GET', `/api/datasets/${dataset.id}/feedback.csv`, { cookie: cookies.clinician })).text();
    for (const formula of ['=1+2', '+SUM(A1)', '-2+3', '@cmd']) expect(after).toContain(`"'${formula}"`);
    expect(after).not.toMatch(/(^|,)"[=+\-@]/m);
    expect(after).toContain(`/viewer/?id=${dataset.id}#${VIEW}`);
  });

  it('summarises both ranks: count, mean, sample standard deviation and range', async () => {
    const fresh = await addDataset('Summary study');
    await grant(clinician, fresh.id);
    await grant(viewer, fresh.id);
    const empty = await (await call('GET', `/api/datasets/${fresh.id}/feedback/summary`, { cookie: cookies.viewer })).json();
    expect(empty).toEqual({
      count: 0,
      quality: { mean: null, sd: null, min: null, max: null },
      feature: { mean: null, sd: null, min: null, max: null },
    });
    for (const [quality, feature] of [
      [2, 10],
      [4, 10],
      [4, 40],
      [4, 40],
      [5, 60],
      [5, 60],
      [7, 90],
      [9, 90],
    ])
      await post(cookies.clinician, entry({ quality, feature }), newKey(), fresh.id);
    const summary = await (await call('GET', `/api/datasets/${fresh.id}/feedback/summary`, { cookie: cookies.viewer })).json<{
      count: number;
      quality: { mean: number; sd: number; min: number; max: number };
      feature: { mean: number; sd: number };
    }>();
    expect(summary.count).toBe(8);
    expect(summary.quality.mean).toBe(5);
    // Σ(x − 5)² = 32 over n − 1 = 7.
    expect(summary.quality.sd).toBeCloseTo(Math.sqrt(32 / 7), 12);
    expect([summary.quality.min, summary.quality.max]).toEqual([2, 9]);
    expect(summary.feature.mean).toBe(50);
    expect(summary.feature.sd).toBeCloseTo(Math.sqrt((1600 * 2 + 100 * 2 + 100 * 2 + 1600 * 2) / 7), 9);
  });
});

describe('deleting feedback', () => {
  it('lets an admin delete an entry with a reason, audited; others cannot; another dataset’s id is not found', async () => {
    const { entry: saved } = await (await post(cookies.clinician, entry({ comments: 'to delete' }))).json<{ entry: { id: string } }>();
    const reason = { reason: 'Test entry, not a review.' };
    const path = `/api/datasets/${dataset.id}/feedback/${saved.id}`;
    expect((await call('DELETE', path, { cookie: cookies.clinician, body: reason })).status).toBe(403);
    const elsewhere = await addDataset('Elsewhere');
    expect(
      (await call('DELETE', `/api/datasets/${elsewhere.id}/feedback/${saved.id}`, { cookie: cookies.admin, body: reason })).status,
    ).toBe(404);
    const before = await count();
    // Moderation says why: no reason, or an empty one, removes nothing.
    for (const body of [undefined, {}, { reason: '  ' }]) {
      const refused = await call('DELETE', path, { cookie: cookies.admin, ...(body ? { body } : {}) });
      expect(refused.status).toBe(400);
    }
    expect(await count()).toBe(before);
    expect((await call('DELETE', path, { cookie: cookies.admin, body: reason })).status).toBe(204);
    expect(await count()).toBe(before - 1);
    expect((await call('DELETE', path, { cookie: cookies.admin, body: reason })).status).toBe(404);
    const record = await env.DB.prepare(
      "SELECT actor_id, target, outcome, detail FROM audit_log WHERE action = 'feedback.deleted' ORDER BY seq DESC LIMIT 1",
    ).first<{ actor_id: string; target: string; outcome: string; detail: string }>();
    expect(record).toMatchObject({ actor_id: admin.id, target: `dataset ${dataset.id}`, outcome: 'ok' });
    expect(JSON.parse(record!.detail)).toMatchObject({ entry: saved.id, author: clinician.id, reason: reason.reason });
  });
});

describe('the newest entries first', () => {
  it('gives the newest N, oldest of them first, with the total and whether older ones exist', async () => {
    const fresh = await addDataset('Newest study');
    await grant(clinician, fresh.id);
    for (let i = 0; i < 5; i++) {
      const made = await call('POST', `/api/datasets/${fresh.id}/feedback`, {
        cookie: cookies.clinician,
        headers: { 'Idempotency-Key': crypto.randomUUID() },
        body: { ...entry({ comments: `entry ${i}` }) },
      });
      expect(made.status).toBe(201);
    }
    const page = await (await call('GET', `/api/datasets/${fresh.id}/feedback?newest=3`, { cookie: cookies.clinician })).json<{
      entries: Array<{ comments: string }>;
      cursor: number;
      total: number;
      more: boolean;
    }>();
    expect(page.entries.map((e) => e.comments)).toEqual(['entry 2', 'entry 3', 'entry 4']);
    expect([page.cursor, page.total, page.more]).toEqual([0, 5, true]);
    const all = await (await call('GET', `/api/datasets/${fresh.id}/feedback?newest=10`, { cookie: cookies.clinician })).json<{
      entries: unknown[];
      more: boolean;
    }>();
    expect([all.entries.length, all.more]).toEqual([5, false]);
    expect((await call('GET', `/api/datasets/${fresh.id}/feedback?newest=0`, { cookie: cookies.clinician })).status).toBe(400);
  });
});
