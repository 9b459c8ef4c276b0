// npm run preview:seed  (CI only, after preview:config and the migrations)
// Seeds a pull request's preview database with the synthetic demo data and the demo accounts, so
// a reviewer can sign in. The secrets come from the preview environment, never from the log:
//   TESSERA_PASSWORD_PEPPER, TESSERA_TOTP_KEY   the preview Worker's PASSWORD_PEPPER and TOTP_KEY
//   PREVIEW_DEMO_PASSWORD                       the demo accounts' password (reviewers hold it)
//   PREVIEW_DEMO_TOTP                           the demo admin's TOTP secret, base32
import { seedDemoUsers } from '../admin/demo';
import { seedSamples } from '../datasets/samples';
import { defineCli, parseCommandLine, runCli, UsageError } from '../lib/cli';
import { remoteStore } from '../lib/store';

const NEEDED = ['TESSERA_PASSWORD_PEPPER', 'TESSERA_TOTP_KEY', 'PREVIEW_DEMO_PASSWORD', 'PREVIEW_DEMO_TOTP'] as const;

const CLI = defineCli({ name: 'preview:seed', usage: `usage: preview:seed  (needs ${NEEDED.join(', ')} in the environment)`, options: {} });

runCli(CLI, async (argv) => {
  parseCommandLine(CLI, argv);
  const missing = NEEDED.filter((name) => !process.env[name]);
  if (missing.length) throw new UsageError(`set ${missing.join(', ')}`);
  if (!/^[A-Z2-7]{16,}$/.test(process.env['PREVIEW_DEMO_TOTP']!)) throw new UsageError('PREVIEW_DEMO_TOTP is a base32 secret (A-Z, 2-7)');
  const store = remoteStore('preview', 'ci:preview');
  try {
    for (const title of await seedSamples(store)) console.log(`[tessera] seeded dataset: ${title}`);
    const accounts = await seedDemoUsers(
      store,
      { pepper: process.env['TESSERA_PASSWORD_PEPPER']!, totpKey: process.env['TESSERA_TOTP_KEY']! },
      { password: process.env['PREVIEW_DEMO_PASSWORD']!, totpSecret: process.env['PREVIEW_DEMO_TOTP']! },
    );
    // Names only: the password and the TOTP secret stay in the environment's secrets.
    console.log(`[tessera] demo accounts: ${accounts.map((a) => `${a.username} (${a.role})`).join(', ')}`);
  } finally {
    await store.close();
  }
});
