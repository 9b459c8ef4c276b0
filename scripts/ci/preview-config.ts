// npm run preview:config -- <pull-request-number> <d1-database-id>
// CI only: points wrangler.toml's preview environment at the pull request's own D1 database
// (tessera-pr-<n>), so a branch's migrations never touch a database other branches use. The
// checkout is thrown away after the job; the file is rewritten in place (its comments go).
import { readFileSync, writeFileSync } from 'node:fs';
import { defineCli, parseCommandLine, runCli, UsageError } from '../lib/cli';
import { fromRoot } from '../lib/paths';
import { previewConfig, previewDatabaseName } from './preview';

const CLI = defineCli({ name: 'preview:config', usage: 'usage: preview:config -- <pull-request-number> <d1-database-id>', options: {} });

runCli(CLI, async (argv) => {
  const { positionals } = parseCommandLine(CLI, argv);
  const [pr, id] = positionals;
  if (!pr || !id) throw new UsageError('name the pull request number and the database id');
  const path = fromRoot('wrangler.toml');
  writeFileSync(path, previewConfig(readFileSync(path, 'utf8'), Number(pr), id));
  console.log(`[tessera] env.preview now uses ${previewDatabaseName(Number(pr))} (${id})`);
});
