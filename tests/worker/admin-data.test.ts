import { env } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import { auditStatement } from '../../worker/src/db/audit';
import { addDataset, addUser, call, sessionCookie, type TestUser } from './helpers';

let admin: TestUser;
let cookie: string;

beforeAll(async () => {
  admin = await addUser('admin');
  cookie = await sessionCookie(admin);
});

type Page = { entries: Array<{ seq: number; at: number; action: string; target: string; actorId: string | null }>; next: number | null };
const page = async (query: string) => (await call('GET', `/api/admin/audit?${query}`, { cookie })).json<Page>();

describe('the audit log for admins', () => {
  it('filters by actor, action, outcome, a part of the target and a time range, and pages through', async () => {
    const tag = crypto.randomUUID().slice(0, 8);
    const t0 = Date.now() - 10_000;
    await env.DB.batch(
      Array.from({ length: 5 }, (_, i) =>
        auditStatement(
          env.DB,
          { actorId: `actor-${tag}`, action: 'test.event', target: `dataset ${tag}-${i}`, outcome: i === 4 ? 'failed' : 'ok' },
          t0 + i * 1000,
        ),
      ),
    );
    expect((await page(`actor=actor-${tag}`)).entries).toHaveLength(5);
    expect((await page(`target=${tag}-3`)).entries.map((e) => e.target)).toEqual([`dataset ${tag}-3`]);
    expect((await page(`actor=actor-${tag}&outcome=failed`)).entries).toHaveLength(1);
    const range = await page(`actor=actor-${tag}&since=${t0 + 1000}&until=${t0 + 3000}`);
    expect(range.entries.map((e) => e.target)).toEqual([`dataset ${tag}-2`, `dataset ${tag}-1`]);
    const first = await page(`actor=actor-${tag}&limit=2`);
    expect(first.entries).toHaveLength(2);
    const second = await page(`actor=actor-${tag}&limit=2&before=${first.next}`);
    const third = await page(`actor=actor-${tag}&limit=2&before=${second.next}`);
    expect([...first.entries, ...second.entries, ...third.entries].map((e) => e.target)).toEqual(
      [4, 3, 2, 1, 0].map((i) => `dataset ${tag}-${i}`),
    );
    expect(third.next).toBeNull();
    // Odd filter text is only text: no error, no match.
    expect((await page(`target=${encodeURIComponent("%' OR 1=1 --")}`)).entries).toEqual([]);
  });

  it('exports the filtered log as CSV that a spreadsheet cannot run, and records the export', async () => {
    const tag = crypto.randomUUID().slice(0, 8);
    await env.DB.batch([
      auditStatement(env.DB, {
        actorId: null,
        action: 'session.signin',
        target: `=HYPERLINK("http://evil.example/${tag}")`,
        outcome: 'failed',
      }),
      auditStatement(env.DB, { actorId: null, action: 'session.signin', target: `+${tag}`, outcome: 'failed' }),
    ]);
    const response = await call('GET', `/api/admin/audit.csv?target=${tag}`, { cookie });
    expect(response.status).toBe(200);
    expect(response.headers.get('Content-Type')).toMatch(/^text\/csv/);
    expect(response.headers.get('Cache-Control')).toBe('no-store');
    const lines = (await response.text())
      .replace(/^\uFEFF/, '')
      .trim()
      .split('\r\n');
    expect(lines[0]).toBe('"seq","time (UTC)","actor","action","target","outcome","detail"');
    expect(lines).toHaveLength(3);
    expect(lines[1]).toContain(`"'+${tag}"`);
    expect(lines[2]).toContain(`"'=HYPERLINK(""http://evil.example/${tag}"")"`);
    const recorded = await env.DB.prepare(
      "SELECT actor_id, detail FROM audit_log WHERE action = 'audit.export' ORDER BY seq DESC LIMIT 1",
    ).first<{ actor_id: string; detail: string }>();
    expect(recorded!.actor_id).toBe(admin.id);
    expect(JSON.parse(recorded!.detail)).toMatchObject({ entries: 2, filter: { target: tag } });
  });
});

describe('datasets for admins', () => {
  it('lists each with its montage pages and their bytes, never the storage prefix', async () => {
    const dataset = await addDataset('Costed study');
    const { datasets } = await (await call('GET', '/api/admin/datasets', { cookie })).json<{
      datasets: Array<{ id: string; pages: number; bytes: number }>;
    }>();
    const row = datasets.find((d) => d.id === dataset.id)!;
    expect(row).toMatchObject({ pages: 1, bytes: dataset.page.length });
    expect(JSON.stringify(datasets)).not.toContain(dataset.prefix);
    // A coarse level's pages are stored objects too.
    const large = await addDataset('Costed large study', { coarse: true });
    const again = await (await call('GET', '/api/admin/datasets', { cookie })).json<{
      datasets: Array<{ id: string; pages: number; bytes: number }>;
    }>();
    expect(again.datasets.find((d) => d.id === large.id)).toMatchObject({ pages: 2, bytes: large.page.length + large.coarse!.length });
  });
});
