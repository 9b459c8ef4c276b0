import { R2_DELETE_LIMIT } from '../../contracts/storage';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { hostname, tmpdir, userInfo } from 'node:os';
import { join } from 'node:path';
import { Miniflare } from 'miniflare';
import { bin, fromRoot } from './paths';
import { mustRun, run } from './run';
import { bindingsFor } from './wrangler-config';
import { InputError } from '../../converter/errors';

export type SqlValue = string | number | null;
/** A statement and its parameters. */
export type Statement = [sql: string, params: SqlValue[]];

/** Who runs a script (its audit rows' actor): `--as NAME`, or the operating-system user at this host. */
export function defaultOperator(): string {
  let user = 'unknown';
  try {
    user = userInfo().username;
  } catch {
    // No passwd entry (some containers): the host alone.
  }
  return `${user}@${hostname()}`;
}

/** `--as NAME` checked (1 to 64 printable characters), or the default operator. */
export function operatorOf(given: string | undefined): string {
  if (given === undefined) return defaultOperator();
  if (!/^[\x21-\x7e][\x20-\x7e]{0,63}$/.test(given)) throw new InputError('--as takes a name of 1 to 64 printable characters');
  return given;
}

/** The audit row of a change a script made, written in the same batch as the change. */
export function auditStatement(store: Store, action: string, target: string, detail: Record<string, unknown>, via: string): Statement {
  return [
    "INSERT INTO audit_log (at, actor_id, action, target, outcome, detail) VALUES (?, ?, ?, ?, 'ok', ?)",
    [Date.now(), `cli:${store.operator}`.slice(0, 128), action, target, JSON.stringify({ via, operator: store.operator, ...detail })],
  ];
}

/**
 * What the admin scripts need of D1 and R2, local or remote. Local goes through Miniflare on the
 * same state folder wrangler dev uses (fast, bound parameters); remote goes through wrangler.
 */
export interface Store {
  readonly where: string;
  /** Who is acting through this store (the actor of the audit rows it writes). */
  readonly operator: string;
  query<T>(sql: string, params?: SqlValue[]): Promise<T[]>;
  run(sql: string, params?: SqlValue[]): Promise<void>;
  /** Statements that succeed or fail together: a change and its audit row. */
  batch(statements: Statement[]): Promise<void>;
  putObject(key: string, body: Uint8Array, contentType: string): Promise<void>;
  deleteObject(key: string): Promise<void>;
  /** Deletes many objects, in calls R2 allows (at most R2_DELETE_LIMIT keys each; one a call through wrangler). */
  deleteObjects(keys: readonly string[]): Promise<void>;
  /** The object's bytes, or null when there is none. */
  getObject(key: string): Promise<Uint8Array | null>;
  close(): Promise<void>;
}

/**
 * The Worker the local store runs in Miniflare: each call is one request to it, over Miniflare's
 * asynchronous dispatchFetch. (Miniflare's binding proxies, getD1Database and getR2Bucket, make
 * each call a blocking request through a helper thread; under load one came back without its
 * answer, an AssertionError inside Miniflare that stopped the e2e server in CI.)
 */
const STORE_WORKER = `
const json = (value, status = 200) => new Response(JSON.stringify(value), { status, headers: { 'content-type': 'application/json' } });
const statement = (db, [sql, params]) => db.prepare(sql).bind(...params);
export default {
  async fetch(request, env) {
    const url = new URL(request.url);
    const key = url.searchParams.get('key');
    try {
      switch (url.pathname) {
        case '/query': return json((await statement(env.DB, await request.json()).all()).results);
        case '/run': await statement(env.DB, await request.json()).run(); return json(null);
        case '/batch': await env.DB.batch((await request.json()).map((s) => statement(env.DB, s))); return json(null);
        case '/put':
          await env.MONTAGES.put(key, await request.arrayBuffer(), { httpMetadata: { contentType: request.headers.get('content-type') } });
          return json(null);
        case '/delete': await env.MONTAGES.delete(await request.json()); return json(null);
        case '/get': {
          const object = await env.MONTAGES.get(key);
          return object ? new Response(object.body) : new Response(null, { status: 404 });
        }
      }
      return json({ error: 'no such store call' }, 400);
    } catch (err) {
      return json({ error: err instanceof Error ? err.message : String(err) }, 500);
    }
  },
};
`;

/** The local store under `persistTo` (default `.wrangler/state`, where wrangler dev keeps it). */
export function localStore(persistTo = fromRoot('.wrangler', 'state'), operator = defaultOperator()): Store {
  const { databaseId, bucketName } = bindingsFor();
  const mf = new Miniflare({
    modules: true,
    script: STORE_WORKER,
    d1Databases: { DB: databaseId },
    r2Buckets: { MONTAGES: bucketName },
    d1Persist: join(persistTo, 'v3', 'd1'),
    r2Persist: join(persistTo, 'v3', 'r2'),
  });
  /** One call to the store Worker; its error (D1's or R2's message) is thrown here as an Error. */
  const call = async (path: string, init: { body?: string | Uint8Array; headers?: Record<string, string> } = {}) => {
    const response = await mf.dispatchFetch(`http://store${path}`, { method: 'POST', ...init });
    if (response.ok || response.status === 404) return response;
    const { error } = (await response.json()) as { error?: string };
    throw new Error(error ?? `local store call ${path} failed (${response.status})`);
  };
  /** A call with a JSON body, answered in JSON. */
  const callJson = async (path: string, body: unknown) => await (await call(path, { body: JSON.stringify(body) })).json();
  const keyed = (path: string, key: string) => `${path}?key=${encodeURIComponent(key)}`;
  return {
    where: `local (${persistTo})`,
    operator,
    query: async <T>(text: string, params: SqlValue[] = []) => (await callJson('/query', [text, params])) as T[],
    run: async (text, params = []) => void (await callJson('/run', [text, params])),
    batch: async (statements) => void (await callJson('/batch', statements)),
    async putObject(key, body, contentType) {
      await call(keyed('/put', key), { body, headers: { 'content-type': contentType } });
    },
    deleteObject: async (key) => void (await callJson('/delete', [key])),
    async deleteObjects(keys) {
      for (let i = 0; i < keys.length; i += R2_DELETE_LIMIT) await callJson('/delete', keys.slice(i, i + R2_DELETE_LIMIT));
    },
    async getObject(key) {
      const response = await call(keyed('/get', key));
      return response.status === 404 ? null : new Uint8Array(await response.arrayBuffer());
    },
    close: () => mf.dispose(),
  };
}

/** An SQL literal for wrangler's --command, which takes no bound parameters. */
export function sqlLiteral(value: SqlValue): string {
  if (value === null) return 'NULL';
  if (typeof value === 'number') {
    if (!Number.isFinite(value)) throw new Error('non-finite number in SQL');
    return String(value);
  }
  if (value.includes('\0')) throw new Error('NUL byte in SQL text');
  return `'${value.replaceAll("'", "''")}'`;
}

/** Replaces each `?` (outside quotes) with the next parameter as a literal. */
export function inlineParams(sql: string, params: SqlValue[]): string {
  let i = 0;
  let quoted = false;
  let out = '';
  for (const ch of sql) {
    if (ch === "'") quoted = !quoted;
    if (ch === '?' && !quoted) {
      if (i >= params.length) throw new Error('more placeholders than parameters');
      out += sqlLiteral(params[i++]!);
    } else out += ch;
  }
  if (i !== params.length) throw new Error('more parameters than placeholders');
  return out;
}

/** The real account's D1 and R2 of a wrangler environment, through wrangler (needs CLOUDFLARE_API_TOKEN). */
export function remoteStore(env = 'production', operator = defaultOperator()): Store {
  const { bucketName } = bindingsFor(env);
  const wrangler = (args: string[]) => mustRun(bin('wrangler'), [...args, '--env', env]);
  const scratch = mkdtempSync(join(tmpdir(), 'tessera-remote-'));
  const execute = async (sql: string, params: SqlValue[]) => executeAll([[sql, params]]);
  // One file, one wrangler call: D1 runs a file's statements as one batch.
  const executeAll = async (statements: Statement[]) => {
    const file = join(scratch, 'statement.sql');
    writeFileSync(file, statements.map(([sql, params]) => `${inlineParams(sql, params)};\n`).join(''));
    const output = await wrangler(['d1', 'execute', 'DB', '--remote', '--json', '--file', file]);
    const parsed = JSON.parse(output.slice(output.indexOf('['))) as Array<{ results: unknown[] }>;
    return parsed[0]?.results ?? [];
  };
  return {
    where: `remote (env ${env})`,
    operator,
    query: async <T>(sql: string, params: SqlValue[] = []) => (await execute(sql, params)) as T[],
    run: async (sql, params = []) => void (await execute(sql, params)),
    batch: async (statements) => void (await executeAll(statements)),
    async putObject(key, body, contentType) {
      const file = join(scratch, 'object');
      writeFileSync(file, body);
      await wrangler(['r2', 'object', 'put', `${bucketName}/${key}`, '--remote', '--file', file, '--content-type', contentType]);
    },
    async deleteObject(key) {
      await wrangler(['r2', 'object', 'delete', `${bucketName}/${key}`, '--remote']);
    },
    async deleteObjects(keys) {
      for (const key of keys) await wrangler(['r2', 'object', 'delete', `${bucketName}/${key}`, '--remote']);
    },
    async getObject(key) {
      const file = join(scratch, 'download');
      const result = await run(bin('wrangler'), ['r2', 'object', 'get', `${bucketName}/${key}`, '--remote', '--file', file, '--env', env], {
        capture: true,
      });
      return result.code === 0 ? new Uint8Array(readFileSync(file)) : null;
    },
    close: async () => rmSync(scratch, { recursive: true, force: true }),
  };
}
