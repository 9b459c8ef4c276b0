import { applyD1Migrations } from 'cloudflare:test';
import { env } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';

interface MasterRow {
  type: string;
  name: string;
  tbl_name: string;
  sql: string | null;
}

/** Strips comments and formatting, so only the meaning of each CREATE statement is compared. */
function normalise(sql: string | null): string {
  return (sql ?? '')
    .replace(/--[^\n]*/g, ' ')
    .replace(/\s+/g, ' ')
    .replace(/\s*([(),])\s*/g, '$1')
    .trim()
    .toLowerCase();
}

async function schemaOf(db: D1Database): Promise<Array<Omit<MasterRow, 'sql'> & { sql: string }>> {
  const { results } = await db
    .prepare(
      "SELECT type, name, tbl_name, sql FROM sqlite_master WHERE name NOT LIKE 'sqlite_%' AND name NOT LIKE '_cf_%' AND name <> 'd1_migrations' ORDER BY type, name",
    )
    .all<MasterRow>();
  return results.map((row) => ({ ...row, sql: normalise(row.sql) }));
}

describe('schema.sql and migrations/', () => {
  it('produce the same tables, indexes and triggers', async () => {
    await applyD1Migrations(env.SCHEMA_DB, env.SCHEMA_MIGRATIONS, 'schema_sql_applied');
    const fromMigrations = await schemaOf(env.DB);
    const fromSchema = (await schemaOf(env.SCHEMA_DB)).filter((row) => row.name !== 'schema_sql_applied');
    expect(fromMigrations.map((row) => row.name)).toEqual(
      expect.arrayContaining(['users', 'sessions', 'datasets', 'dataset_grants', 'feedback', 'audit_log', 'login_throttle']),
    );
    expect(fromMigrations).toEqual(fromSchema);
  });
});

describe('constraints', () => {
  const now = Date.now();
  const addUser = (id: string, role: string) =>
    env.DB.prepare("INSERT INTO users (id, username, role, password_hash, created_at, updated_at) VALUES (?, ?, ?, 'x', ?, ?)")
      .bind(id, id, role, now, now)
      .run();
  const addDataset = (id: string) =>
    env.DB.prepare("INSERT INTO datasets (id, title, object_prefix, manifest, created_at, updated_at) VALUES (?, 'T', ?, '{}', ?, ?)")
      .bind(id, `datasets/${id}`, now, now)
      .run();
  const addFeedback = (id: string, datasetId: string, quality: number, feature: number) =>
    env.DB.prepare(
      "INSERT INTO feedback (id, dataset_id, idempotency_key, name, email, phone, quality, feature, created_at) VALUES (?, ?, ?, 'N', '', '', ?, ?, ?)",
    )
      .bind(id, datasetId, `key-${id}-0000`, quality, feature, now)
      .run();

  it('refuses unknown roles', async () => {
    await expect(addUser('u-bad', 'superuser')).rejects.toThrow(/CHECK/);
    await addUser('u-ok', 'clinician');
  });

  it('keeps ranks within 1..100', async () => {
    await addDataset('d-ranks');
    await expect(addFeedback('f0', 'd-ranks', 0, 50)).rejects.toThrow(/CHECK/);
    await expect(addFeedback('f101', 'd-ranks', 50, 101)).rejects.toThrow(/CHECK/);
    await addFeedback('f1', 'd-ranks', 1, 100);
  });

  it('refuses feedback for a dataset that does not exist', async () => {
    await expect(addFeedback('f-orphan', 'no-such-dataset', 50, 50)).rejects.toThrow(/FOREIGN KEY/);
  });

  it('deletes feedback and grants with their dataset', async () => {
    await addUser('u-grant', 'viewer');
    await addDataset('d-gone');
    await addFeedback('f-gone', 'd-gone', 10, 20);
    await env.DB.prepare('INSERT INTO dataset_grants (dataset_id, user_id, granted_at) VALUES (?, ?, ?)')
      .bind('d-gone', 'u-grant', now)
      .run();
    await env.DB.prepare('DELETE FROM datasets WHERE id = ?').bind('d-gone').run();
    const left = await env.DB.prepare(
      "SELECT (SELECT count(*) FROM feedback WHERE dataset_id = 'd-gone') AS f, (SELECT count(*) FROM dataset_grants WHERE dataset_id = 'd-gone') AS g",
    ).first<{ f: number; g: number }>();
    expect(left).toEqual({ f: 0, g: 0 });
  });

  it('keeps the audit log append-only', async () => {
    await env.DB.prepare("INSERT INTO audit_log (at, action, outcome) VALUES (?, 'test.event', 'ok')").bind(now).run();
    await expect(env.DB.exec("UPDATE audit_log SET action = 'forged'")).rejects.toThrow(/append-only/);
    await expect(env.DB.exec('DELETE FROM audit_log')).rejects.toThrow(/append-only/);
  });
});
