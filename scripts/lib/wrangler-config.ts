import { readFileSync } from 'node:fs';
import { parse } from 'smol-toml';
import { fromRoot } from './paths';

/** The bindings of one wrangler.toml environment that scripts need. */
export interface Bindings {
  env: string | undefined;
  databaseName: string;
  databaseId: string;
  bucketName: string;
}

type Section = {
  d1_databases?: Array<{ binding: string; database_name: string; database_id: string }>;
  r2_buckets?: Array<{ binding: string; bucket_name: string }>;
};

/** Reads the DB and MONTAGES bindings of the top level (local) or of a named environment. */
export function bindingsFor(env?: string): Bindings {
  const config = parse(readFileSync(fromRoot('wrangler.toml'), 'utf8')) as Section & { env?: Record<string, Section> };
  const section = env ? config.env?.[env] : config;
  if (!section) throw new Error(`wrangler.toml has no environment "${env}"`);
  const db = section.d1_databases?.find((d) => d.binding === 'DB');
  const bucket = section.r2_buckets?.find((b) => b.binding === 'MONTAGES');
  if (!db || !bucket) throw new Error(`wrangler.toml${env ? ` env.${env}` : ''} lacks the DB or MONTAGES binding`);
  return { env, databaseName: db.database_name, databaseId: db.database_id, bucketName: bucket.bucket_name };
}
