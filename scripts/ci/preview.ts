// Per-pull-request preview deployments: what the preview workflow's scripts compute.
import { parse, stringify } from 'smol-toml';
import { UsageError } from '../lib/cli';

type Config = { env?: { preview?: { d1_databases?: Array<{ binding: string; database_name: string; database_id: string }> } } };

/** The preview database of one pull request. */
export const previewDatabaseName = (pr: number) => `tessera-pr-${pr}`;

/** wrangler.toml's text with env.preview's DB binding on the pull request's database; the rest unchanged. */
export function previewConfig(toml: string, pr: number, databaseId: string): string {
  if (!Number.isInteger(pr) || pr < 1) throw new UsageError('the pull request number is a positive integer');
  if (!/^[0-9a-f-]{36}$/.test(databaseId)) throw new UsageError('the database id is a UUID, as `wrangler d1 list --json` gives it');
  const config = parse(toml) as Config;
  const db = config.env?.preview?.d1_databases?.find((d) => d.binding === 'DB');
  if (!db) throw new UsageError('wrangler.toml has no env.preview DB binding');
  db.database_name = previewDatabaseName(pr);
  db.database_id = databaseId;
  return `${stringify(config)}\n`;
}
