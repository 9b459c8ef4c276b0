import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { sealSecret, newTotpSecret } from '../../worker/src/auth/totp';
import { generatePassword } from '../../worker/src/auth/password';
import { fromRoot } from '../lib/paths';
import type { Store } from '../lib/store';
import { addUser, setGrant } from './users';

/** Local development only: one account per role, their passwords kept in .wrangler (never committed). */
export const DEMO_FILE = fromRoot('.wrangler', 'demo-accounts.json');

export interface DemoAccount {
  username: string;
  role: 'admin' | 'clinician' | 'viewer';
  password: string;
  totpSecret?: string;
}

const PEOPLE = [
  { username: 'demo-admin', role: 'admin', name: 'Ada Admin', email: 'ada.admin@example.org', phone: '+41 21 555 01 00' },
  { username: 'demo-clinician', role: 'clinician', name: 'Dr Carla Clinician', email: 'carla@example.org', phone: '+41 21 555 01 01' },
  { username: 'demo-viewer', role: 'viewer', name: 'Victor Viewer', email: 'victor@example.org', phone: '+41 21 555 01 02' },
] as const;

/**
 * Creates the demo accounts that do not exist yet (the admin with TOTP enrolled, so its code can be
 * printed) and grants the clinician and viewer every dataset. Returns all demo accounts.
 * Locally each gets a fresh password, kept in DEMO_FILE. A preview deployment passes `shared`
 * instead (one password and TOTP secret its reviewers hold as secrets): nothing is written to disk
 * and accounts seeded at an earlier push are left as they are.
 */
export async function seedDemoUsers(
  store: Store,
  secrets: { pepper: string; totpKey: string },
  shared?: { password: string; totpSecret: string },
): Promise<DemoAccount[]> {
  const saved: DemoAccount[] = !shared && existsSync(DEMO_FILE) ? JSON.parse(readFileSync(DEMO_FILE, 'utf8')) : [];
  const accounts: DemoAccount[] = [];
  for (const person of PEOPLE) {
    const [row] = await store.query<{ id: string }>('SELECT id FROM users WHERE username = ?', [person.username]);
    const known = shared
      ? {
          username: person.username,
          role: person.role,
          password: shared.password,
          ...(person.role === 'admin' ? { totpSecret: shared.totpSecret } : {}),
        }
      : saved.find((a) => a.username === person.username);
    if (row && known) {
      accounts.push(known);
      continue;
    }
    if (row) await store.run('DELETE FROM users WHERE id = ?', [row.id]); // its password was lost with the file
    const password = shared?.password ?? generatePassword();
    const totp = person.role === 'admin' ? (shared?.totpSecret ?? newTotpSecret(person.username).secret) : undefined;
    await addUser(store, secrets.pepper, {
      ...person,
      password,
      ...(totp ? { totpSecretSealed: await sealSecret(totp, secrets.totpKey) } : {}),
    });
    accounts.push({ username: person.username, role: person.role, password, ...(totp ? { totpSecret: totp } : {}) });
  }
  if (!shared) writeFileSync(DEMO_FILE, `${JSON.stringify(accounts, null, 2)}\n`, { mode: 0o600 });
  const missing = await store.query<{ username: string; id: string }>(
    `SELECT u.username, d.id FROM users u CROSS JOIN datasets d
     WHERE u.username IN ('demo-clinician', 'demo-viewer') AND NOT EXISTS (SELECT 1 FROM dataset_grants g WHERE g.user_id = u.id AND g.dataset_id = d.id)`,
  );
  for (const { username, id } of missing) await setGrant(store, username, id, true);
  return accounts;
}
