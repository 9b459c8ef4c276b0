import { env } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import { MAX_MARKS_PER_USER, type Mark, type MarksPage } from '../../contracts/api/marks';
import { addDataset, addUser, call, grant, sessionCookie, TEST_VIEW, type TestUser } from './helpers';

// The test manifest is a 4×4×2 volume of 1 mm voxels at the origin: it fills [-0.5, 3.5] × [-0.5, 3.5] × [-0.5, 1.5] mm.
let dataset: { id: string };
let author: TestUser;
let other: TestUser;
let viewer: TestUser;
let admin: TestUser;
const cookies: Record<string, string> = {};

beforeAll(async () => {
  dataset = await addDataset('Marked study');
  [author, other, viewer, admin] = [
    await addUser('clinician'),
    await addUser('clinician'),
    await addUser('viewer'),
    await addUser('admin'),
  ];
  for (const u of [author, other, viewer]) await grant(u, dataset.id);
  for (const [name, u] of Object.entries({ author, other, viewer, admin })) cookies[name] = await sessionCookie(u);
});

const path = () => `/api/datasets/${dataset.id}/marks`;
const ruler = (over: Record<string, unknown> = {}) => ({
  id: crypto.randomUUID(),
  kind: 'ruler',
  points: [
    [0, 0, 0],
    [3, 4, 0],
  ],
  label: 'Lesion length',
  colour: '#FF8800',
  view: TEST_VIEW,
  ...over,
});
const post = (who: string, body: unknown) => call('POST', path(), { cookie: cookies[who]!, body });
const list = async (who: string, after?: number) =>
  (await call('GET', `${path()}${after === undefined ? '' : `?after=${after}`}`, { cookie: cookies[who]! })).json<MarksPage>();
const auditOf = (mark: string) =>
  env.DB.prepare("SELECT action, actor_id FROM audit_log WHERE action LIKE 'mark.%' AND json_extract(detail, '$.mark') = ? ORDER BY seq")
    .bind(mark)
    .all<{ action: string; actor_id: string }>();

describe('marks', () => {
  it('a clinician makes a mark in patient space; every granted reader sees it with its author; sending it again makes one', async () => {
    const body = ruler();
    const made = await post('author', body);
    expect(made.status).toBe(201);
    const { mark } = await made.json<{ mark: Mark }>();
    expect(mark).toMatchObject({
      id: body.id,
      kind: 'ruler',
      points: [
        [0, 0, 0],
        [3, 4, 0],
      ],
      plane: null,
      colour: '#ff8800',
      label: 'Lesion length',
      mine: true,
      author: author.username,
    });
    const again = await post('author', body);
    expect(again.status).toBe(200);
    const seen = await list('viewer');
    expect(seen.marks.filter((m) => m.id === body.id)).toHaveLength(1);
    expect(seen.marks.find((m) => m.id === body.id)).toMatchObject({ mine: false, author: author.username });
    expect((await auditOf(body.id)).results).toEqual([{ action: 'mark.create', actor_id: author.id }]);
  });

  it('refuses a wrong shape, a point outside the study, odd text, and viewers', async () => {
    const bad: Array<[Record<string, unknown>, string]> = [
      [{ kind: 'ruler', points: [[0, 0, 0]] }, 'points'],
      [
        {
          kind: 'point',
          points: [
            [0, 0, 0],
            [1, 1, 1],
          ],
        },
        'points',
      ],
      [
        {
          kind: 'ellipse',
          points: [
            [1, 1, 0],
            [2, 2, 0],
          ],
        },
        'plane',
      ],
      [{ kind: 'point', points: [[1, 1, 1]], plane: 'axial' }, 'plane'],
      [
        {
          kind: 'polygon',
          plane: 'axial',
          points: [
            [0, 0, 0],
            [1, 0, 0],
          ],
        },
        'points',
      ],
      [{ kind: 'star', points: [[0, 0, 0]] }, 'kind'],
      [{ points: [[0, 0, Number.NaN]] }, 'points.0.2'],
      [
        {
          points: [
            [0, 0, 0],
            [3, 4, 60],
          ],
        },
        'points.1',
      ],
      [{ label: 'two\nlines' }, 'label'],
      [{ colour: 'red' }, 'colour'],
      [{ id: 'not-a-uuid' }, 'id'],
      [{ view: 'v=garbage' }, 'view'],
    ];
    for (const [over, field] of bad) {
      const response = await post('author', JSON.parse(JSON.stringify(ruler(over))) as unknown);
      expect(response.status, JSON.stringify(over)).toBe(400);
      const { error } = await response.json<{ error: { fields: Record<string, string> } }>();
      expect(Object.keys(error.fields), JSON.stringify(over)).toContain(field);
    }
    // 20 mm beyond the edge is still on the study (a ruler end just past the skin).
    expect(
      (
        await post(
          'author',
          ruler({
            points: [
              [0, 0, 0],
              [3, 4, 21],
            ],
          }),
        )
      ).status,
    ).toBe(201);
    expect((await post('viewer', ruler())).status).toBe(403);
  });

  it('only the author changes a mark; the author or an admin deletes it; each change audited', async () => {
    const body = ruler({
      kind: 'ellipse',
      plane: 'axial',
      points: [
        [1, 1, 0],
        [2, 3, 0],
      ],
    });
    expect((await post('author', body)).status).toBe(201);
    const at = `${path()}/${body.id}`;
    expect((await call('PATCH', at, { cookie: cookies['other']!, body: { label: 'Mine now' } })).status).toBe(403);
    const changed = await call('PATCH', at, {
      cookie: cookies['author']!,
      body: {
        label: 'Cyst',
        note: 'Round, thin wall.',
        points: [
          [1, 1, 0],
          [2, 2, 0],
        ],
      },
    });
    expect(changed.status).toBe(200);
    expect((await changed.json<{ mark: Mark }>()).mark).toMatchObject({
      label: 'Cyst',
      note: 'Round, thin wall.',
      points: [
        [1, 1, 0],
        [2, 2, 0],
      ],
      kind: 'ellipse',
    });
    expect((await call('PATCH', at, { cookie: cookies['author']!, body: { points: [[1, 1, 0]] } })).status).toBe(400);
    expect((await call('DELETE', at, { cookie: cookies['other']! })).status).toBe(403);
    expect((await call('DELETE', at, { cookie: cookies['admin']! })).status).toBe(204);
    expect((await call('DELETE', at, { cookie: cookies['author']! })).status).toBe(404);
    expect((await auditOf(body.id)).results.map((r) => [r.action, r.actor_id])).toEqual([
      ['mark.create', author.id],
      ['mark.update', author.id],
      ['mark.delete', admin.id],
    ]);
  });

  it('gives what changed after a cursor: new and changed marks as they are now, deleted ids, each once', async () => {
    const start = (await list('other')).cursor;
    const a = ruler();
    const b = ruler();
    await post('author', a);
    await post('author', b);
    await call('PATCH', `${path()}/${a.id}`, { cookie: cookies['author']!, body: { label: 'Changed' } });
    await call('DELETE', `${path()}/${b.id}`, { cookie: cookies['author']! });
    const page = await list('other', start);
    expect(page.marks.map((m) => [m.id, m.label])).toEqual([[a.id, 'Changed']]);
    expect(page.deleted).toEqual([b.id]);
    expect(page.cursor).toBeGreaterThan(start);
    const nothing = await list('other', page.cursor);
    expect([nothing.marks, nothing.deleted, nothing.cursor]).toEqual([[], [], page.cursor]);
    expect((await call('GET', `${path()}?after=-1`, { cookie: cookies['other']! })).status).toBe(400);
  });

  it('keeps at most the cap per user and dataset, even when posts arrive together', async () => {
    const capped = await addUser('clinician');
    await grant(capped, dataset.id);
    cookies['capped'] = await sessionCookie(capped);
    const now = Date.now();
    await env.DB.batch(
      Array.from({ length: MAX_MARKS_PER_USER - 2 }, (_, i) =>
        env.DB.prepare(
          "INSERT INTO marks (id, dataset_id, user_id, kind, points, colour, created_at, updated_at) VALUES (?, ?, ?, 'point', '[[0,0,0]]', '#ffffff', ?, ?)",
        ).bind(crypto.randomUUID(), dataset.id, capped.id, now + i, now + i),
      ),
    );
    const results = await Promise.all(Array.from({ length: 6 }, () => post('capped', ruler())));
    expect(results.map((r) => r.status).sort()).toEqual([201, 201, 409, 409, 409, 409]);
    expect(await env.DB.prepare('SELECT count(*) AS n FROM marks WHERE user_id = ?').bind(capped.id).first('n')).toBe(MAX_MARKS_PER_USER);
  });

  it('exports a dataset’s marks as CSV a spreadsheet cannot run', async () => {
    await post('author', ruler({ label: '=HYPERLINK("http://evil.example")', note: '+1 more' }));
    const response = await call('GET', `${path()}.csv`, { cookie: cookies['viewer']! });
    expect(response.status).toBe(200);
    expect(response.headers.get('Content-Type')).toMatch(/^text\/csv/);
    const text = await response.text();
    expect(text).toContain(`"'=HYPERLINK(""http://evil.example"")"`);
    expect(text).toContain(`"'+1 more"`);
    expect(text).toContain('"0.00 0.00 0.00; 3.00 4.00 0.00"');
  });
});

describe('feedback that cites marks', () => {
  const submit = (marks: string[]) =>
    call('POST', `/api/datasets/${dataset.id}/feedback`, {
      cookie: cookies['author']!,
      headers: { 'Idempotency-Key': crypto.randomUUID() },
      body: {
        name: 'Dr Author',
        email: 'author@example.org',
        phone: '',
        quality: 80,
        feature: 70,
        comments: 'See the marks.',
        view: TEST_VIEW,
        marks,
      },
    });

  it('keeps the cited marks of its own study, shows them in the list and the CSV, and loses one that is deleted', async () => {
    const a = ruler();
    const b = ruler({ kind: 'point', points: [[1, 1, 1]] });
    await post('author', a);
    await post('author', b);
    const made = await submit([a.id, b.id, a.id]);
    expect(made.status).toBe(201);
    const { entry } = await made.json<{ entry: { id: string; marks: string[] } }>();
    expect(entry.marks.sort()).toEqual([a.id, b.id].sort());
    const listed = await (await call('GET', `/api/datasets/${dataset.id}/feedback`, { cookie: cookies['viewer']! })).json<{
      entries: Array<{ id: string; marks: string[] }>;
    }>();
    expect(listed.entries.find((e) => e.id === entry.id)!.marks.sort()).toEqual([a.id, b.id].sort());
    const csv = await (await call('GET', `/api/datasets/${dataset.id}/feedback.csv`, { cookie: cookies['author']! })).text();
    expect(csv.split('\r\n')[0]).toMatch(/"marks cited"$/);
    expect(csv).toMatch(new RegExp(`"(${a.id} ${b.id}|${b.id} ${a.id})"`));
    await call('DELETE', `${path()}/${b.id}`, { cookie: cookies['author']! });
    const after = await (await call('GET', `/api/datasets/${dataset.id}/feedback`, { cookie: cookies['viewer']! })).json<{
      entries: Array<{ id: string; marks: string[] }>;
    }>();
    expect(after.entries.find((e) => e.id === entry.id)!.marks).toEqual([a.id]);
  });

  it('refuses to cite a mark of another study, or one that does not exist, and saves nothing', async () => {
    const elsewhere = await addDataset('Another study');
    await grant(author, elsewhere.id);
    const foreign = ruler();
    expect((await call('POST', `/api/datasets/${elsewhere.id}/marks`, { cookie: cookies['author']!, body: foreign })).status).toBe(201);
    const before = await env.DB.prepare('SELECT count(*) AS n FROM feedback WHERE dataset_id = ?').bind(dataset.id).first('n');
    for (const marks of [[foreign.id], [crypto.randomUUID()], ['not-a-uuid']]) {
      const refused = await submit(marks);
      expect(refused.status).toBe(400);
      expect(Object.keys((await refused.json<{ error: { fields: Record<string, string> } }>()).error.fields)[0]).toMatch(/^marks/);
    }
    expect(await env.DB.prepare('SELECT count(*) AS n FROM feedback WHERE dataset_id = ?').bind(dataset.id).first('n')).toBe(before);
  });
});
