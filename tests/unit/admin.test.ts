import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { addUser, findUser, resetPassword, setDisabled, setGrant, setRole, resetTotp, auditEntries } from '../../scripts/admin/users';
import { applyLocalMigrations } from '../../scripts/lib/local-setup';
import { localStore, type Store } from '../../scripts/lib/store';
import { verifyPassword } from '../../worker/src/auth/password';

const PEPPER = 'unit-test-pepper';
const persist = mkdtempSync(join(tmpdir(), 'tessera-admin-'));
let store: Store;

beforeAll(async () => {
  await applyLocalMigrations(persist);
  store = localStore(persist);
}, 60_000);
afterAll(async () => {
  await store?.close();
  rmSync(persist, { recursive: true, force: true });
});

const sessionsOf = async (id: string) => (await store.query<{ n: number }>('SELECT count(*) AS n FROM sessions WHERE user_id = ?', [id]))[0]!.n;
const addSession = (id: string) => store.run("INSERT INTO sessions (token_hash, user_id, created_at, last_seen_at, expires_at) VALUES (?, ?, 0, 0, 0)", [crypto.randomUUID(), id]);

describe('admin CLI operations on a real local D1', () => {
  it('creates a user with a one-time password that must be changed, hashed as the Worker checks it', async () => {
    const created = await addUser(store, PEPPER, { username: 'dr.jones', role: 'clinician', email: 'jones@example.org' });
    expect(created.oneTime).toBe(true);
    expect(created.password).toMatch(/^[A-Za-z2-9]{20}$/);
    const [row] = await store.query<{ password_hash: string; must_change_password: number }>('SELECT password_hash, must_change_password FROM users WHERE id = ?', [created.id]);
    expect(row!.must_change_password).toBe(1);
    expect(await verifyPassword(created.password, row!.password_hash, PEPPER)).toBe(true);
    await expect(addUser(store, PEPPER, { username: 'dr.jones', role: 'viewer' })).rejects.toThrow(/taken/);
    await expect(addUser(store, PEPPER, { username: 'x', role: 'viewer' })).rejects.toThrow(/usernames/);
    await expect(addUser(store, PEPPER, { username: 'weakling', role: 'viewer', password: 'password' })).rejects.toThrow(/at least 12/);
  });

  it('ends sessions on role change, disable, password reset and TOTP reset', async () => {
    const { id } = await addUser(store, PEPPER, { username: 'nurse.ratched', role: 'clinician' });
    for (const change of [() => setRole(store, 'nurse.ratched', 'viewer'), () => setDisabled(store, 'nurse.ratched', true), () => resetPassword(store, PEPPER, 'nurse.ratched'), () => resetTotp(store, 'nurse.ratched')]) {
      await addSession(id);
      await change();
      expect(await sessionsOf(id)).toBe(0);
    }
    expect((await findUser(store, 'nurse.ratched')).role).toBe('viewer');
  });

  it('grants and revokes, refusing unknown datasets, and audits every change', async () => {
    const now = Date.now();
    await store.run("INSERT INTO datasets (id, title, object_prefix, manifest, created_at, updated_at) VALUES ('d-1', 'T', 'datasets/aa', '{}', ?, ?)", [now, now]);
    await addUser(store, PEPPER, { username: 'dr.who', role: 'viewer' });
    await setGrant(store, 'dr.who', 'd-1', true);
    expect(await store.query('SELECT 1 FROM dataset_grants WHERE dataset_id = ?', ['d-1'])).toHaveLength(1);
    await setGrant(store, 'dr.who', 'd-1', false);
    expect(await store.query('SELECT 1 FROM dataset_grants WHERE dataset_id = ?', ['d-1'])).toHaveLength(0);
    await expect(setGrant(store, 'dr.who', 'nope', true)).rejects.toThrow(/no dataset/);
    const actions = (await auditEntries(store, 0, 100)).map((e) => e.action);
    expect(actions).toEqual(expect.arrayContaining(['user.create', 'user.update', 'user.password_reset', 'user.totp_reset', 'grant.add', 'grant.revoke']));
    expect(JSON.stringify(await auditEntries(store, 0, 100))).not.toMatch(/pbkdf2/);
  });
});
