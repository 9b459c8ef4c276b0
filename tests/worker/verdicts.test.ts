import { env } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import type { VerdictEntry } from '../../contracts/api/verdicts';
import { addDataset, addSegmentation, addUser, call, grant, sessionCookie, type TestUser } from './helpers';

let reviewer: TestUser;
let second: TestUser;
let reader: TestUser;
let cookies: Record<'reviewer' | 'second' | 'reader', string>;
let dataset: { id: string; prefix: string };
let segmentation: string;

const path = (value: number | string = 1, seg = segmentation) =>
  `/api/datasets/${dataset.id}/segmentations/${seg}/segments/${value}/verdict`;
const put = (cookie: string, body: unknown, value: number | string = 1) => call('PUT', path(value), { cookie, body });
const list = async (cookie: string) =>
  (await (await call('GET', `/api/datasets/${dataset.id}/verdicts`, { cookie })).json<{ verdicts: VerdictEntry[] }>()).verdicts;

beforeAll(async () => {
  reviewer = await addUser('clinician');
  second = await addUser('clinician');
  reader = await addUser('viewer');
  dataset = await addDataset('Reviewed study');
  segmentation = (await addSegmentation(dataset)).id;
  for (const u of [reviewer, second, reader]) await grant(u, dataset.id);
  cookies = { reviewer: await sessionCookie(reviewer), second: await sessionCookie(second), reader: await sessionCookie(reader) };
});

describe('verdicts on segments', () => {
  it('keep one verdict per reviewer and segment, replaced when changed, each change audited with what it was', async () => {
    const first = await put(cookies.reviewer, { verdict: 'accept' });
    expect(first.status).toBe(200);
    expect((await first.json<{ verdict: VerdictEntry }>()).verdict).toMatchObject({
      segment: 1,
      verdict: 'accept',
      comment: '',
      mine: true,
      author: reviewer.username,
    });
    const changed = await put(cookies.reviewer, { verdict: 'correct', comment: '  The lower edge leaks.  ' });
    expect((await changed.json<{ verdict: VerdictEntry }>()).verdict).toMatchObject({
      verdict: 'correct',
      comment: 'The lower edge leaks.',
    });
    await put(cookies.second, { verdict: 'reject' });
    const seen = await list(cookies.reader);
    expect(seen.map((v) => [v.author, v.verdict, v.mine])).toEqual(
      expect.arrayContaining([
        [reviewer.username, 'correct', false],
        [second.username, 'reject', false],
      ]),
    );
    expect(seen).toHaveLength(2);
    const audit = await env.DB.prepare("SELECT detail FROM audit_log WHERE actor_id = ? AND action = 'verdict.set' ORDER BY seq")
      .bind(reviewer.id)
      .all<{ detail: string }>();
    expect(audit.results.map((r) => JSON.parse(r.detail))).toEqual([
      expect.objectContaining({ segment: 1, verdict: 'accept', previous: null }),
      expect.objectContaining({ segment: 1, verdict: 'correct', previous: 'accept', comment: 'The lower edge leaks.' }),
    ]);
  });

  it('are given by clinicians with the grant, not by viewers nor by clinicians without it', async () => {
    expect((await put(cookies.reader, { verdict: 'accept' })).status).toBe(403);
    const stranger = await addUser('clinician');
    expect((await put(await sessionCookie(stranger), { verdict: 'accept' })).status).toBe(404);
  });

  it('refuse a segment, a segmentation or a mark the study does not have, and a verdict that is not one', async () => {
    expect((await put(cookies.reviewer, { verdict: 'accept' }, 99)).status).toBe(404);
    expect((await call('PUT', path(1, 'f'.repeat(24)), { cookie: cookies.reviewer, body: { verdict: 'accept' } })).status).toBe(404);
    expect((await call('PUT', path(1, 'not-an-id'), { cookie: cookies.reviewer, body: { verdict: 'accept' } })).status).toBe(404);
    const other = await addDataset('Elsewhere');
    const markId = crypto.randomUUID();
    await env.DB.prepare(
      "INSERT INTO marks (id, dataset_id, user_id, kind, points, colour, created_at, updated_at) VALUES (?, ?, ?, 'point', '[[0,0,0]]', '#ffffff', 0, 0)",
    )
      .bind(markId, other.id, reviewer.id)
      .run();
    const wrongMark = await put(cookies.reviewer, { verdict: 'reject', mark: markId });
    expect(wrongMark.status).toBe(400);
    expect(await wrongMark.json()).toMatchObject({ error: { code: 'invalid_request', fields: { mark: 'No such mark on this study.' } } });
    const bad = await put(cookies.reviewer, { verdict: 'maybe' });
    expect(bad.status).toBe(400);
    // Nothing of these changed the reviewer's verdict.
    expect((await list(cookies.reviewer)).find((v) => v.mine)).toMatchObject({ verdict: 'correct' });
  });

  it('are withdrawn by their reviewer alone, and go with their segmentation', async () => {
    expect((await call('DELETE', path(), { cookie: cookies.second })).status).toBe(204);
    expect((await call('DELETE', path(), { cookie: cookies.second })).status).toBe(404);
    expect((await list(cookies.reviewer)).map((v) => v.author)).toEqual([reviewer.username]);
    await env.DB.prepare('DELETE FROM segmentations WHERE id = ?').bind(segmentation).run();
    expect(await list(cookies.reviewer)).toEqual([]);
    segmentation = (await addSegmentation(dataset, 'again')).id;
  });

  it('export as CSV with the segment names, cells that could be formulas made plain text', async () => {
    await put(cookies.reviewer, { verdict: 'reject', comment: '=HYPERLINK("http://evil")' });
    const response = await call('GET', `/api/datasets/${dataset.id}/verdicts.csv`, { cookie: cookies.reader });
    expect(response.headers.get('Content-Type')).toBe('text/csv; charset=utf-8');
    const text = await response.text();
    expect(text).toContain('"segmentation","segment value","segment","reviewer","verdict","comment","mark","updated (UTC)"');
    expect(text).toContain(`"again","1","Liver","${reviewer.username}","Rejected","'=HYPERLINK(""http://evil"")"`);
  });
});
