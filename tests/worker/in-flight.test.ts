// A request in flight while an admin changes the account: it must not write back what it loaded.
import { env } from 'cloudflare:workers';
import { describe, expect, it } from 'vitest';
import { addUser, call, heldCall, PASSWORD, sessionCookie, signIn } from './helpers';

const row = (id: string) =>
  env.DB.prepare('SELECT role, disabled, display_name AS name, email FROM users WHERE id = ?')
    .bind(id)
    .first<{ role: string; disabled: number; name: string; email: string }>();

/** Lets the Worker reach the point where it waits for the body (it has loaded the session and the user by then). */
const settle = () => new Promise((resolve) => setTimeout(resolve, 200));

describe('a request in flight', () => {
  it('does not undo a disabling: profile changes sent before it finish writing nothing, and the account stays disabled', async () => {
    const admin = await addUser('admin');
    const adminCookie = await sessionCookie(admin);
    const user = await addUser('clinician');
    const cookie = await sessionCookie(user);
    const held = [1, 2, 3].map((i) => heldCall('PATCH', '/api/profile', { cookie, body: { name: `Dr Slow ${i}` } }));
    await settle();
    expect((await call('PATCH', `/api/admin/users/${user.id}`, { cookie: adminCookie, body: { disabled: true } })).status).toBe(200);
    for (const request of held) request.release();
    const statuses = await Promise.all(held.map(async (request) => (await request.response).status));
    expect(statuses).toEqual([401, 401, 401]);
    expect(await row(user.id)).toMatchObject({ disabled: 1, name: `Dr ${user.username}` });
    expect((await signIn(user.username, PASSWORD)).response.status).toBe(401);
  });

  it('does not undo a demotion', async () => {
    const admin = await addUser('admin');
    const adminCookie = await sessionCookie(admin);
    const user = await addUser('clinician');
    const cookie = await sessionCookie(user);
    const held = heldCall('PATCH', '/api/profile', { cookie, body: { email: 'slow@example.org' } });
    await settle();
    expect((await call('PATCH', `/api/admin/users/${user.id}`, { cookie: adminCookie, body: { role: 'viewer' } })).status).toBe(200);
    held.release();
    await held.response;
    expect(await row(user.id)).toMatchObject({ role: 'viewer', disabled: 0 });
  });

  it('an admin change writes only the fields it was sent: a disabling in flight is not undone by a rename, nor the user’s own email', async () => {
    const [first, second] = [await addUser('admin'), await addUser('admin')];
    const user = await addUser('clinician');
    const rename = heldCall('PATCH', `/api/admin/users/${user.id}`, { cookie: await sessionCookie(first), body: { name: 'Dr Renamed' } });
    await settle();
    expect((await call('PATCH', '/api/profile', { cookie: await sessionCookie(user), body: { email: 'own@example.org' } })).status).toBe(
      200,
    );
    expect(
      (await call('PATCH', `/api/admin/users/${user.id}`, { cookie: await sessionCookie(second), body: { disabled: true } })).status,
    ).toBe(200);
    rename.release();
    expect((await rename.response).status).toBe(200);
    expect(await row(user.id)).toMatchObject({ disabled: 1, name: 'Dr Renamed', email: 'own@example.org' });
  });
});
