// What a signed-in user can add to the logs by looping: denials audited in aggregate, writes on a budget.
import { env } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';
import { WRITE_BUDGETS } from '../../contracts/api/budgets';
import { DENIAL_WINDOW_MS } from '../../worker/src/auth/budgets';
import { housekeep } from '../../worker/src/housekeeping';
import { addDataset, addUser, call, grant, sessionCookie, TEST_VIEW } from './helpers';

const deniedRows = (actorId: string) =>
  env.DB.prepare("SELECT target, detail FROM audit_log WHERE actor_id = ? AND action = 'access.denied' ORDER BY seq")
    .bind(actorId)
    .all<{ target: string; detail: string }>()
    .then((r) => r.results.map((row) => ({ target: row.target, detail: JSON.parse(row.detail) as Record<string, unknown> })));

/** As if the current window of denials had ended. */
const endWindows = (actorId: string) =>
  env.DB.prepare('UPDATE rate_windows SET window_start = window_start - ? WHERE key LIKE ?')
    .bind(DENIAL_WINDOW_MS + 1, `deny:${actorId}|%`)
    .run();

describe('denied requests in the audit log', () => {
  it('a user looping a forbidden route writes one row, and the count of the rest in one more', async () => {
    const viewer = await addUser('viewer');
    const cookie = await sessionCookie(viewer);
    for (let i = 0; i < 50; i++) expect((await call('GET', '/api/admin/users', { cookie })).status).toBe(403);
    expect(await deniedRows(viewer.id)).toEqual([{ target: 'GET /api/admin/users', detail: { reason: 'needs admin' } }]);
    // The next window's first denial writes its row with the count the last one only tallied.
    await endWindows(viewer.id);
    expect((await call('DELETE', `/api/admin/users/${viewer.id}/sessions`, { cookie })).status).toBe(403);
    const rows = await deniedRows(viewer.id);
    expect(rows).toHaveLength(2);
    expect(rows[1]!.detail).toEqual({ reason: 'needs admin', repeatedBefore: 49 });
  });

  it('the hourly housekeeping reports a window that ended with no denial after it', async () => {
    const viewer = await addUser('viewer');
    const cookie = await sessionCookie(viewer);
    const hidden = await addDataset('Not granted');
    for (let i = 0; i < 12; i++) expect((await call('GET', `/api/datasets/${hidden.id}/marks`, { cookie })).status).toBe(404);
    expect(await deniedRows(viewer.id)).toHaveLength(1);
    await endWindows(viewer.id);
    await housekeep(env);
    const rows = await deniedRows(viewer.id);
    expect(rows).toHaveLength(2);
    expect(rows[1]!.detail).toMatchObject({ repeated: 11 });
    // Reported once: the window is gone.
    await housekeep(env);
    expect(await deniedRows(viewer.id)).toHaveLength(2);
  });
});

describe('write budgets', { timeout: 120_000 }, () => {
  it(`refuse a user’s feedback past ${WRITE_BUDGETS.feedback.limit} entries an hour, with Retry-After; others still write`, async () => {
    const dataset = await addDataset('Budget study');
    const [looper, colleague] = [await addUser('clinician'), await addUser('clinician')];
    for (const u of [looper, colleague]) await grant(u, dataset.id);
    const post = async (cookie: string, i: number) =>
      call('POST', `/api/datasets/${dataset.id}/feedback`, {
        cookie,
        headers: { 'Idempotency-Key': `budget-${crypto.randomUUID()}` },
        body: {
          name: 'Dr Loop',
          email: 'loop@example.org',
          phone: '+41 21 555 01 02',
          quality: 50,
          feature: 50,
          comments: `entry ${i}`,
          view: TEST_VIEW,
        },
      });
    const cookie = await sessionCookie(looper);
    const statuses: number[] = [];
    for (let i = 0; i < WRITE_BUDGETS.feedback.limit + 5; i++) statuses.push((await post(cookie, i)).status);
    expect(statuses.filter((s) => s === 201)).toHaveLength(WRITE_BUDGETS.feedback.limit);
    expect(statuses.slice(-5)).toEqual([429, 429, 429, 429, 429]);
    const refused = await post(cookie, 999);
    expect(Number(refused.headers.get('Retry-After'))).toBeGreaterThan(0);
    expect((await refused.json<{ error: { code: string } }>()).error.code).toBe('too_many_writes');
    const stored = await env.DB.prepare('SELECT count(*) AS n FROM feedback WHERE user_id = ?').bind(looper.id).first('n');
    expect(stored).toBe(WRITE_BUDGETS.feedback.limit);
    expect((await post(await sessionCookie(colleague), 0)).status).toBe(201);
    // The refusals are audited in aggregate too: one row.
    const audited = await env.DB.prepare("SELECT count(*) AS n FROM audit_log WHERE actor_id = ? AND action = 'feedback.write'")
      .bind(looper.id)
      .first('n');
    expect(audited).toBe(1);
  });

  it('refuse marks past the hourly budget: creating, changing and deleting all count, and the change log stops growing', async () => {
    const dataset = await addDataset('Marks budget study');
    const author = await addUser('clinician');
    await grant(author, dataset.id);
    const cookie = await sessionCookie(author);
    const events = () =>
      env.DB.prepare('SELECT count(*) AS n FROM dataset_events WHERE dataset_id = ?').bind(dataset.id).first<number>('n');
    const mark = (label: string) => ({ id: crypto.randomUUID(), kind: 'point', points: [[1, 1, 0]], label, colour: '#ff0000' });
    const first = mark('first');
    expect((await call('POST', `/api/datasets/${dataset.id}/marks`, { cookie, body: first })).status).toBe(201);
    // Most of the hour's budget spent already (as by a loop): two writes are left.
    await env.DB.prepare('UPDATE rate_windows SET count = ? WHERE key = ?')
      .bind(WRITE_BUDGETS.marks.limit - 2, `write:marks:${author.id}`)
      .run();
    expect((await call('PATCH', `/api/datasets/${dataset.id}/marks/${first.id}`, { cookie, body: { label: 'changed' } })).status).toBe(200);
    expect((await call('DELETE', `/api/datasets/${dataset.id}/marks/${first.id}`, { cookie })).status).toBe(204);
    const before = await events();
    const refused = await call('POST', `/api/datasets/${dataset.id}/marks`, { cookie, body: mark('one too many') });
    expect(refused.status).toBe(429);
    expect(Number(refused.headers.get('Retry-After'))).toBeGreaterThan(0);
    expect(await events()).toBe(before);
    // The refused mark's batch wrote nothing: no mark, no audit row of its creation.
    expect(await env.DB.prepare('SELECT count(*) AS n FROM marks WHERE dataset_id = ?').bind(dataset.id).first('n')).toBe(0);
    const created = await env.DB.prepare("SELECT count(*) AS n FROM audit_log WHERE actor_id = ? AND action = 'mark.create'")
      .bind(author.id)
      .first('n');
    expect(created).toBe(1);
  });
});
