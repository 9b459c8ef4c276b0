// npm run admin -- <command> [--remote] [--env E] [--as NAME]
//   user add <username> --role admin|clinician|viewer [--name N] [--email E] [--phone P] [--password-stdin]
//   user role <username> <role> | user disable <username> | user enable <username>
//   user reset-password <username> [--password-stdin] | user totp-reset <username> | user list
//   user invite <username> | totp-invite <username>
//   grant <username> <dataset-id> | revoke <username> <dataset-id>
//   group add --member ID,DATE,LABEL --member … | group set <group-id> --member … | group remove <group-id> | group list
//   sessions kill <username>
//   audit [--since 2026-01-01|24h] [--limit N]
//   uploads | uploads prune [--all]
// Locally the pepper comes from .dev.vars; with --remote set TESSERA_PASSWORD_PEPPER to the value
// given to `wrangler secret put PASSWORD_PEPPER`, so hashes made here verify in the Worker.
import { readFileSync } from 'node:fs';
import { defineCli, integerOption, parseCommandLine, runCli, UsageError } from '../lib/cli';
import { InputError } from '../../converter/errors';
import { readDevVars } from '../lib/local-setup';
import { localStore, operatorOf, remoteStore, type Store } from '../lib/store';
import { parseSince } from './cli-args';
import { listUploads, pruneUploads } from './uploads';
import { listGroupMembers, parseMember, removeGroup, saveGroup } from './groups';
import {
  addUser,
  auditEntries,
  checkRole,
  createInvite,
  killSessions,
  listUsers,
  resetPassword,
  resetTotp,
  setDisabled,
  setGrant,
  setRole,
} from './users';

function pepperFor(remote: boolean): string {
  const pepper = remote ? process.env['TESSERA_PASSWORD_PEPPER'] : readDevVars()['PASSWORD_PEPPER'];
  if (!pepper)
    throw new InputError(
      remote ? 'set TESSERA_PASSWORD_PEPPER to the Worker secret PASSWORD_PEPPER' : '.dev.vars has no PASSWORD_PEPPER; run npm start once',
    );
  return pepper;
}

async function run(
  store: Store,
  words: string[],
  values: Record<string, string | boolean | string[] | undefined>,
  remote: boolean,
): Promise<void> {
  const [group, action, ...rest] = words;
  const stdinPassword = () => (values['password-stdin'] ? readFileSync(0, 'utf8').replace(/\r?\n$/, '') : undefined);
  const one = (what: string) => {
    const value = group === 'user' ? rest[0] : action;
    if (!value) throw new InputError(`name the ${what}`);
    return value;
  };
  if (group === 'user' && action === 'add') {
    const username = one('username');
    const password = stdinPassword();
    const created = await addUser(store, pepperFor(remote), {
      username,
      role: checkRole(values['role'] as string | undefined),
      ...(values['name'] ? { name: String(values['name']) } : {}),
      ...(values['email'] ? { email: String(values['email']) } : {}),
      ...(values['phone'] ? { phone: String(values['phone']) } : {}),
      ...(password !== undefined ? { password } : {}),
    });
    console.log(`created ${username} (${created.id})${created.oneTime ? `; one-time password: ${created.password}` : ''}`);
    if (values['role'] === 'admin') console.log(`admins enrol their second factor with a code: npm run admin -- totp-invite ${username}`);
  } else if (group === 'user' && action === 'role') {
    await setRole(store, one('username'), checkRole(rest[1]));
    console.log(`${rest[0]} is now ${rest[1]}; their sessions ended`);
  } else if (group === 'user' && (action === 'disable' || action === 'enable')) {
    await setDisabled(store, one('username'), action === 'disable');
    console.log(`${rest[0]} ${action}d`);
  } else if (group === 'user' && action === 'reset-password') {
    const result = await resetPassword(store, pepperFor(remote), one('username'), stdinPassword());
    console.log(result.oneTime ? `one-time password for ${rest[0]}: ${result.password}` : `password of ${rest[0]} set`);
  } else if (group === 'user' && action === 'totp-reset') {
    await resetTotp(store, one('username'));
    console.log(`second factor of ${rest[0]} reset; they enrol again at their next sign-in`);
  } else if (group === 'totp-invite' || (group === 'user' && action === 'invite')) {
    const username = group === 'totp-invite' ? action : rest[0];
    if (!username) throw new UsageError(`${group === 'totp-invite' ? 'totp-invite' : 'user invite'} needs a username`);
    const purpose = group === 'totp-invite' ? 'totp' : 'password';
    const { code, expiresAt } = await createInvite(store, username, purpose);
    const until = new Date(expiresAt).toISOString().replace('T', ' ').slice(0, 16);
    console.log(
      purpose === 'totp'
        ? `enrolment code for ${username}: ${code}\n(valid until ${until} UTC, once; they enter it after signing in, under "Set up two-factor sign-in")`
        : `invitation code for ${username}: ${code}\n(valid until ${until} UTC, once; the link is <site>/#invite=${code})`,
    );
  } else if (group === 'user' && action === 'list') {
    for (const u of await listUsers(store))
      console.log(`${u.username.padEnd(24)} ${u.role.padEnd(10)} ${u.disabled ? 'disabled' : 'enabled '} ${u.totp_enabled ? 'totp' : ''}`);
  } else if (group === 'grant' || group === 'revoke') {
    if (!action || !rest[0]) throw new UsageError(`${group} needs a username and a dataset id`);
    await setGrant(store, action, rest[0], group === 'grant');
    console.log(`${group === 'grant' ? 'granted' : 'revoked'} ${rest[0]} ${group === 'grant' ? 'to' : 'from'} ${action}`);
  } else if (group === 'group' && (action === 'add' || action === 'set')) {
    const members = ((values['member'] as string[] | undefined) ?? []).map(parseMember);
    if (action === 'set' && !rest[0]) throw new UsageError('group set needs the group id');
    const id = await saveGroup(store, members, action === 'set' ? rest[0] : undefined);
    console.log(`patient group ${id}: ${members.map((m) => `${m.label} (${m.date})`).join(', ')}`);
  } else if (group === 'group' && action === 'remove') {
    if (!rest[0]) throw new UsageError('group remove needs the group id');
    await removeGroup(store, rest[0]);
    console.log(`patient group ${rest[0]} removed (its datasets stay)`);
  } else if (group === 'group' && action === 'list') {
    const rows = await listGroupMembers(store);
    if (!rows.length) console.log('no patient groups');
    for (const r of rows)
      console.log(`${r.group_id}  ${r.study_date ?? '-'}  ${(r.label ?? '-').padEnd(20)} ${r.dataset_id ?? '-'}  "${r.title ?? ''}"`);
  } else if (group === 'sessions' && action === 'kill') {
    if (!rest[0]) throw new UsageError('sessions kill needs a username');
    await killSessions(store, rest[0]);
    console.log(`sessions of ${rest[0]} ended`);
  } else if (group === 'audit') {
    const limit = integerOption('limit', values['limit'] as string | undefined, 1) ?? 50;
    for (const e of await auditEntries(store, parseSince(values['since'] as string | undefined), limit)) {
      console.log(
        `${new Date(e.at).toISOString()}  ${e.outcome.padEnd(6)} ${e.action.padEnd(22)} actor=${e.actor_id ?? '-'} target=${e.target} ${e.detail}`,
      );
    }
  } else if (group === 'uploads' && action === undefined) {
    const uploads = await listUploads(store);
    if (!uploads.length) console.log('no unfinished uploads');
    for (const u of uploads)
      console.log(
        `${u.id}  ${u.verified}/${u.objects} files  by ${u.username ?? '-'}  ${Date.now() >= u.expires_at ? 'expired' : `until ${new Date(u.expires_at).toISOString()}`}  "${u.title}"`,
      );
  } else if (group === 'uploads' && action === 'prune') {
    const removed = await pruneUploads(store, { all: values['all'] === true });
    console.log(`${removed} unfinished upload${removed === 1 ? '' : 's'} removed with their objects`);
  } else {
    throw new UsageError(group ? `unknown command: ${[group, action].filter(Boolean).join(' ')}` : 'name a command');
  }
}

const ADMIN = defineCli({
  name: 'admin',
  usage: `usage: admin -- <command> [--remote] [--env E]
  user add <username> --role admin|clinician|viewer [--name N] [--email E] [--phone P] [--password-stdin]
  user role <username> <role>            (ends their sessions)
  user disable|enable <username>
  user reset-password <username> [--password-stdin]
  user totp-reset <username>
  user invite <username>                 (a link to choose a password, valid 3 days)
  totp-invite <username>                 (a code to enrol the second factor, valid 30 minutes)
  user list
  grant|revoke <username> <dataset-id>
  group add --member ID,YYYY-MM-DD,LABEL --member …   (datasets of one patient, with the label and study date you give)
  group set <group-id> --member …  |  group remove <group-id>  |  group list
  sessions kill <username>
  audit [--since 24h|7d|2026-01-31] [--limit N]
  uploads                                (unfinished uploads from the admin page)
  uploads prune [--all]                  (those past their expiry, or all unfinished, with their objects)
  Local by default; --remote works on the Cloudflare account (set TESSERA_PASSWORD_PEPPER to the Worker's PASSWORD_PEPPER)`,
  options: {
    role: { type: 'string' },
    name: { type: 'string' },
    email: { type: 'string' },
    phone: { type: 'string' },
    'password-stdin': { type: 'boolean' },
    since: { type: 'string' },
    limit: { type: 'string' },
    all: { type: 'boolean' },
    member: { type: 'string', multiple: true },
    remote: { type: 'boolean', default: false },
    env: { type: 'string' },
    // Who runs this: the audit rows' actor (default: the operating-system user at this host).
    as: { type: 'string' },
  },
});

async function main(argv: string[]): Promise<void> {
  const { values, positionals } = parseCommandLine(ADMIN, argv);
  const remote = values.remote ?? false;
  const store = remote ? remoteStore(values.env ?? 'production', operatorOf(values.as)) : localStore(undefined, operatorOf(values.as));
  try {
    await run(store, positionals, values, remote);
  } finally {
    await store.close();
  }
}

runCli(ADMIN, main);
