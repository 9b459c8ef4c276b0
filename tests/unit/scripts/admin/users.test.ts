import { describe, expect, it } from 'vitest';
import {
  addUser,
  createInvite,
  findUser,
  resetPassword,
  setDisabled,
  setGrant,
  setRole,
  resetTotp,
  auditEntries,
} from '../../../../scripts/admin/users';
import { hashOneTimeCode } from '../../../../worker/src/auth/totp';
import { useLocalStore } from '../local-store';
import { listGroupMembers, parseMember, removeGroup, saveGroup } from '../../../../scripts/admin/groups';
import { operatorOf } from '../../../../scripts/lib/store';
import { verifyPassword } from '../../../../worker/src/auth/password';

const PEPPER = 'unit-test-pepper';
const local = useLocalStore('admin');

const sessionsOf = async (id: string) =>
  (await local.store().query<{ n: number }>('SELECT count(*) AS n FROM sessions WHERE user_id = ?', [id]))[0]!.n;
const addSession = (id: string) =>
  local
    .store()
    .run('INSERT INTO sessions (token_hash, user_id, created_at, last_seen_at, expires_at) VALUES (?, ?, 0, 0, 0)', [
      crypto.randomUUID(),
      id,
    ]);

describe('admin CLI operations on a real local D1', () => {
  it('creates a user with a one-time password that must be changed, hashed as the Worker checks it', async () => {
    const created = await addUser(local.store(), PEPPER, { username: 'dr.jones', role: 'clinician', email: 'jones@example.org' });
    expect(created.oneTime).toBe(true);
    expect(created.password).toMatch(/^[A-Za-z2-9]{20}$/);
    const [row] = await local
      .store()
      .query<{ password_hash: string; must_change_password: number }>(
        'SELECT password_hash, must_change_password FROM users WHERE id = ?',
        [created.id],
      );
    expect(row!.must_change_password).toBe(1);
    expect(await verifyPassword(created.password, row!.password_hash, PEPPER)).toBe(true);
    await expect(addUser(local.store(), PEPPER, { username: 'dr.jones', role: 'viewer' })).rejects.toThrow(/taken/);
    await expect(addUser(local.store(), PEPPER, { username: 'x', role: 'viewer' })).rejects.toThrow(/usernames/);
    await expect(addUser(local.store(), PEPPER, { username: 'weakling', role: 'viewer', password: 'password' })).rejects.toThrow(
      /at least 12/,
    );
  });

  it('ends sessions on role change, disable, password reset and TOTP reset', async () => {
    const { id } = await addUser(local.store(), PEPPER, { username: 'nurse.ratched', role: 'clinician' });
    for (const change of [
      () => setRole(local.store(), 'nurse.ratched', 'viewer'),
      () => setDisabled(local.store(), 'nurse.ratched', true),
      () => resetPassword(local.store(), PEPPER, 'nurse.ratched'),
      () => resetTotp(local.store(), 'nurse.ratched'),
    ]) {
      await addSession(id);
      await change();
      expect(await sessionsOf(id)).toBe(0);
    }
    expect((await findUser(local.store(), 'nurse.ratched')).role).toBe('viewer');
  });

  it('makes a second-factor enrolment code that replaces the last one, stores only its hash and expires in 30 minutes', async () => {
    const store = local.store();
    const { id } = await addUser(store, PEPPER, { username: 'dr.admin', role: 'admin' });
    const first = await createInvite(store, 'dr.admin', 'totp');
    const second = await createInvite(store, 'dr.admin', 'totp');
    expect(second.code).toMatch(/^[0-9a-f]{4}(-[0-9a-f]{4}){7}$/);
    expect(second.code).not.toBe(first.code);
    const rows = await store.query<{ code_hash: string; purpose: string; expires_at: number; created_at: number }>(
      'SELECT code_hash, purpose, expires_at, created_at FROM invites WHERE user_id = ?',
      [id],
    );
    expect(rows).toHaveLength(1);
    expect(rows[0]!.code_hash).toBe(await hashOneTimeCode(second.code));
    expect(rows[0]!.expires_at - rows[0]!.created_at).toBe(30 * 60_000);
    expect(JSON.stringify(await auditEntries(store, 0, 100))).not.toContain(second.code);
    // One with its second factor set gets none until it is reset.
    await store.run('UPDATE users SET totp_enabled = 1 WHERE id = ?', [id]);
    await expect(createInvite(store, 'dr.admin', 'totp')).rejects.toThrow(/totp-reset/);
    await expect(createInvite(store, 'nobody', 'password')).rejects.toThrow(/no user/);
  });

  it('grants and revokes, refusing unknown datasets, and audits every change', async () => {
    const now = Date.now();
    await local
      .store()
      .run(
        "INSERT INTO datasets (id, title, object_prefix, manifest, created_at, updated_at) VALUES ('d-1', 'T', 'datasets/aa', '{}', ?, ?)",
        [now, now],
      );
    await addUser(local.store(), PEPPER, { username: 'dr.who', role: 'viewer' });
    await setGrant(local.store(), 'dr.who', 'd-1', true);
    expect(await local.store().query('SELECT 1 FROM dataset_grants WHERE dataset_id = ?', ['d-1'])).toHaveLength(1);
    await setGrant(local.store(), 'dr.who', 'd-1', false);
    expect(await local.store().query('SELECT 1 FROM dataset_grants WHERE dataset_id = ?', ['d-1'])).toHaveLength(0);
    await expect(setGrant(local.store(), 'dr.who', 'nope', true)).rejects.toThrow(/no dataset/);
    const actions = (await auditEntries(local.store(), 0, 100)).map((e) => e.action);
    expect(actions).toEqual(
      expect.arrayContaining(['user.create', 'user.update', 'user.password_reset', 'user.totp_reset', 'grant.add', 'grant.revoke']),
    );
    expect(JSON.stringify(await auditEntries(local.store(), 0, 100))).not.toMatch(/pbkdf2/);
  });

  it('names who ran each change (the operator, --as) and writes it with the change in one batch', async () => {
    const store = local.store();
    await addUser(store, PEPPER, { username: 'dr.actor', role: 'viewer' });
    await setRole(store, 'dr.actor', 'clinician');
    const rows = await store.query<{ actor_id: string | null; detail: string }>(
      "SELECT actor_id, detail FROM audit_log WHERE action IN ('user.create', 'user.update') ORDER BY seq DESC LIMIT 2",
    );
    expect(store.operator).toMatch(/^.+@.+$/);
    for (const row of rows) {
      expect(row.actor_id).toBe(`cli:${store.operator}`);
      expect(JSON.parse(row.detail)).toMatchObject({ via: 'admin-cli', operator: store.operator });
    }
    // A batch whose audit row cannot be written leaves the change undone too.
    const before = (await findUser(store, 'dr.actor')).role;
    await expect(
      store.batch([
        ['UPDATE users SET role = ? WHERE username = ?', ['viewer', 'dr.actor']],
        ["INSERT INTO audit_log (at, actor_id, action, target, outcome, detail) VALUES (?, ?, '', '', 'ok', '{}')", [Date.now(), 'cli:x']],
      ]),
    ).rejects.toThrow();
    expect((await findUser(store, 'dr.actor')).role).toBe(before);
  });

  it('takes --as NAME of printable characters, and the operating-system user at this host by default', () => {
    expect(operatorOf('alice (ward 3)')).toBe('alice (ward 3)');
    expect(operatorOf(undefined)).toMatch(/^.+@.+$/);
    for (const bad of ['', ' leading space', 'tab\there', 'x'.repeat(65), 'new\nline'])
      expect(() => operatorOf(bad), JSON.stringify(bad)).toThrow(/--as/);
  });
});

// The patient groups share this file's local D1 (one Miniflare, not two).
/** A bare dataset row for the patient-group commands. */
async function addGroupDataset(title: string): Promise<string> {
  const id = crypto.randomUUID();
  await local
    .store()
    .run("INSERT INTO datasets (id, title, object_prefix, manifest, created_at, updated_at) VALUES (?, ?, ?, '{}', 0, 0)", [
      id,
      title,
      `datasets/${id}`,
    ]);
  return id;
}

describe('the admin CLI’s patient groups, on a real local D1', () => {
  it('reads --member as id, date and label (commas kept in the label), and refuses another shape', () => {
    expect(parseMember('abc-1,2025-03-14,CT, contrast')).toEqual({ datasetId: 'abc-1', date: '2025-03-14', label: 'CT, contrast' });
    for (const bad of ['abc-1', 'abc-1,2025-03-14', ',2025-03-14,CT']) expect(() => parseMember(bad)).toThrow(/--member must be/);
  });

  it('makes, lists, replaces and removes a group as the admin page does, each change audited with the operator', async () => {
    const [today, prior, other] = [await addGroupDataset('Today'), await addGroupDataset('Prior'), await addGroupDataset('Other')];
    const id = await saveGroup(local.store(), [
      { datasetId: today, date: '2025-03-14', label: 'CT 2025-03' },
      { datasetId: prior, date: '2024-11-02', label: 'CT 2024-11' },
    ]);
    const listed = (await listGroupMembers(local.store())).filter((r) => r.group_id === id);
    expect(listed.map((r) => [r.title, r.label, r.study_date])).toEqual([
      ['Prior', 'CT 2024-11', '2024-11-02'],
      ['Today', 'CT 2025-03', '2025-03-14'],
    ]);
    // Refusals: the shared contract's and the shared check's words, and nothing written.
    await expect(saveGroup(local.store(), [{ datasetId: other, date: '2025-01-01', label: 'x' }])).rejects.toThrow(/at least two/);
    await expect(
      saveGroup(local.store(), [
        { datasetId: other, date: '2025-01-01', label: 'x' },
        { datasetId: prior, date: '2025-01-02', label: 'y' },
      ]),
    ).rejects.toThrow('“Prior” is already in another patient group.');
    await expect(
      saveGroup(local.store(), [
        { datasetId: other, date: '2025-13-01', label: 'x' },
        { datasetId: today, date: '2025-01-02', label: 'y' },
      ]),
    ).rejects.toThrow(/calendar date/);
    await saveGroup(
      local.store(),
      [
        { datasetId: today, date: '2025-03-14', label: 'CT 2025-03' },
        { datasetId: other, date: '2023-01-01', label: 'MR 2023' },
      ],
      id,
    );
    const replaced = (await listGroupMembers(local.store())).filter((r) => r.group_id === id);
    expect(replaced.map((r) => r.title)).toEqual(['Other', 'Today']);
    await expect(removeGroup(local.store(), 'no-such-group')).rejects.toThrow(/no patient group/);
    await removeGroup(local.store(), id);
    expect((await listGroupMembers(local.store())).filter((r) => r.group_id === id)).toEqual([]);
    const audit = await local
      .store()
      .query<{ action: string; actor_id: string }>('SELECT action, actor_id FROM audit_log WHERE target = ? ORDER BY rowid', [id]);
    expect(audit.map((a) => a.action)).toEqual(['group.create', 'group.edit', 'group.delete']);
    expect(audit.every((a) => a.actor_id.startsWith('cli:'))).toBe(true);
    // The datasets stay.
    expect(await local.store().query('SELECT id FROM datasets WHERE id IN (?, ?, ?)', [today, prior, other])).toHaveLength(3);
  });
});
