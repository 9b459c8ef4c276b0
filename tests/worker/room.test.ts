import { runDurableObjectAlarm, runInDurableObject } from 'cloudflare:test';
import { env } from 'cloudflare:workers';
import { beforeAll, describe, expect, it } from 'vitest';
import { MAX_ROOM_MESSAGE, MAX_SOCKETS_PER_USER, ROOM_RATE, type RoomServerMessage } from '../../contracts/api/room';
import { IDLE_TIMEOUT_MS } from '../../worker/src/auth/sessions';
import { REVALIDATE_BATCH, type ReadingRoom } from '../../worker/src/room/reading-room';
import { addDataset, addUser, call, grant, sessionCookie, TEST_VIEW, type TestUser } from './helpers';

let dataset: { id: string };
let a: TestUser;
let b: TestUser;
let c: TestUser;

beforeAll(async () => {
  dataset = await addDataset('Room study');
  [a, b, c] = [await addUser('clinician'), await addUser('viewer'), await addUser('viewer')];
  for (const u of [a, b, c]) await grant(u, dataset.id);
});

interface Client {
  ws: WebSocket;
  inbox: RoomServerMessage[];
  /** The first message (from now on, or already received when `seen`) that matches. */
  next<T extends RoomServerMessage['type']>(
    type: T,
    match?: (m: Extract<RoomServerMessage, { type: T }>) => boolean,
  ): Promise<Extract<RoomServerMessage, { type: T }>>;
  closed: Promise<number>;
  send(message: unknown): void;
}

/** Opens the room as a browser page would (the site's Origin, the session cookie). */
async function join(cookie: string, headers: Record<string, string> = {}): Promise<Client> {
  const response = await call('GET', `/api/datasets/${dataset.id}/room`, { cookie, headers: { Upgrade: 'websocket', ...headers } });
  expect(response.status).toBe(101);
  const ws = response.webSocket!;
  const inbox: RoomServerMessage[] = [];
  const used = new Set<RoomServerMessage>();
  const listeners: Array<(m: RoomServerMessage) => void> = [];
  // Listening before accepting: what the room says at once (welcome, presence) is not missed.
  ws.addEventListener('message', (event) => {
    const m = JSON.parse(String(event.data)) as RoomServerMessage;
    inbox.push(m);
    for (const l of [...listeners]) l(m);
  });
  const closed = new Promise<number>((resolve) => ws.addEventListener('close', (event) => resolve(event.code)));
  ws.accept();
  return {
    ws,
    inbox,
    closed,
    send: (message) => ws.send(typeof message === 'string' ? message : JSON.stringify(message)),
    next: (type, match = () => true) =>
      new Promise((resolve) => {
        const fits = (m: RoomServerMessage) => !used.has(m) && m.type === type && match(m as never);
        const earlier = inbox.find(fits);
        if (earlier) {
          used.add(earlier);
          return resolve(earlier as never);
        }
        const listener = (m: RoomServerMessage) => {
          if (!fits(m)) return;
          used.add(m);
          listeners.splice(listeners.indexOf(listener), 1);
          resolve(m as never);
        };
        listeners.push(listener);
      }),
  };
}

const presenceWith = (n: number) => (m: { people: unknown[] }) => m.people.length === n;

describe('the reading room', { timeout: 60_000 }, () => {
  it('lets in only a signed-in, granted reader, by a WebSocket from the site itself', async () => {
    const path = `/api/datasets/${dataset.id}/room`;
    expect((await call('GET', path, { headers: { Upgrade: 'websocket' } })).status).toBe(401);
    const outsider = await addUser('viewer');
    expect((await call('GET', path, { cookie: await sessionCookie(outsider), headers: { Upgrade: 'websocket' } })).status).toBe(404);
    expect((await call('GET', path, { cookie: await sessionCookie(a) })).status).toBe(426);
    expect(
      (await call('GET', path, { cookie: await sessionCookie(a), headers: { Upgrade: 'websocket', Origin: 'https://evil.example' } }))
        .status,
    ).toBe(403);
  });

  it('shows who is here, and tells everyone at once when marks or feedback change (after the change is stored)', async () => {
    const one = await join(await sessionCookie(a));
    const welcome = await one.next('welcome');
    const two = await join(await sessionCookie(b));
    const both = await one.next('presence', presenceWith(2));
    expect(both.people.map((p) => p.username).sort()).toEqual([a.username, b.username].sort());
    expect(both.people.find((p) => p.id === welcome.you)!.colour).toMatch(/^#[0-9a-f]{6}$/);

    // A mark is pushed to everyone once it is stored, each with their own `mine`, and says which event it follows.
    const id = crypto.randomUUID();
    const heard = [one.next('marks', (m) => m.marks.some((k) => k.id === id)), two.next('marks', (m) => m.marks.some((k) => k.id === id))];
    const before = (
      await (await call('GET', `/api/datasets/${dataset.id}/marks`, { cookie: await sessionCookie(b) })).json<{ cursor: number }>()
    ).cursor;
    const made = await call('POST', `/api/datasets/${dataset.id}/marks`, {
      cookie: await sessionCookie(a),
      body: { id, kind: 'point', points: [[1, 1, 0]], label: 'Pushed', colour: '#ff0000' },
    });
    expect(made.status).toBe(201);
    const [toAuthor, toViewer] = await Promise.all(heard);
    expect(toAuthor!.marks[0]).toMatchObject({ id, label: 'Pushed', mine: true, author: a.username });
    expect(toViewer!.marks[0]).toMatchObject({ id, mine: false });
    expect(toViewer!.after).toBe(before);
    expect(toViewer!.cursor).toBeGreaterThan(before);
    // What the API gives after the pushed cursor: nothing more (the push was the whole change).
    const after = await (
      await call('GET', `/api/datasets/${dataset.id}/marks?after=${toViewer!.cursor}`, { cookie: await sessionCookie(b) })
    ).json<{ marks: unknown[]; deleted: unknown[] }>();
    expect([after.marks, after.deleted]).toEqual([[], []]);
    // A change is pushed as the row now is, following the creation's event.
    const renamed = two.next('marks', (m) => m.marks.some((k) => k.id === id && k.label === 'Renamed'));
    const patched = await call('PATCH', `/api/datasets/${dataset.id}/marks/${id}`, {
      cookie: await sessionCookie(a),
      body: { label: 'Renamed' },
    });
    expect(patched.status).toBe(200);
    const update = await renamed;
    expect(update.marks[0]).toMatchObject({ id, label: 'Renamed', mine: false, points: [[1, 1, 0]] });
    expect(update.after).toBe(toViewer!.cursor);
    expect(update.cursor).toBeGreaterThan(toViewer!.cursor);
    const gone = two.next('marks', (m) => m.deleted.includes(id));
    expect((await call('DELETE', `/api/datasets/${dataset.id}/marks/${id}`, { cookie: await sessionCookie(a) })).status).toBe(204);
    expect((await gone).after).toBe(update.cursor);
    const feedback = two.next('changed', (m) => m.what === 'feedback');
    await call('POST', `/api/datasets/${dataset.id}/feedback`, {
      cookie: await sessionCookie(a),
      headers: { 'Idempotency-Key': crypto.randomUUID() },
      body: { name: 'Dr A', email: 'a@example.org', phone: '', quality: 70, feature: 60, comments: '', view: TEST_VIEW },
    });
    await feedback;
    two.ws.close(1000, 'bye');
    await one.next('presence', presenceWith(1));
    one.ws.close(1000, 'bye');
  });

  it('relays a presenter’s view to those who follow, and to no one else; a non-presenter cannot speak for the room', async () => {
    const presenter = await join(await sessionCookie(a));
    const me = (await presenter.next('welcome')).you;
    const follower = await join(await sessionCookie(b));
    const bystander = await join(await sessionCookie(c));
    await presenter.next('presence', presenceWith(3));
    presenter.send({ type: 'present', on: true });
    await follower.next('presence', (m) => m.people.some((p) => p.id === me && p.presenting));
    follower.send({ type: 'follow', presenter: me });
    const followers = await presenter.next('presence', (m) => m.people.some((p) => p.following === me));
    expect(followers.people.filter((p) => p.following === me).map((p) => p.username)).toEqual([b.username]);
    const relayed = follower.next('view');
    presenter.send({ type: 'view', view: TEST_VIEW });
    expect(await relayed).toEqual({ type: 'view', from: me, view: TEST_VIEW });
    // The bystander hears nothing of it; a non-presenter's view is refused and goes nowhere.
    const refused = bystander.next('refused');
    bystander.send({ type: 'view', view: TEST_VIEW });
    expect((await refused).reason).toMatch(/Present first/);
    presenter.send({ type: 'ping' });
    await presenter.next('pong');
    expect(bystander.inbox.filter((m) => m.type === 'view')).toEqual([]);
    expect(follower.inbox.filter((m) => m.type === 'view')).toHaveLength(1);
    // Following someone who is not presenting is refused.
    const notPresenting = follower.next('refused');
    follower.send({ type: 'follow', presenter: 'nobody' });
    await notPresenting;
    for (const client of [presenter, follower, bystander]) client.ws.close(1000, 'bye');
  });

  it('closes a socket that sends malformed, oversized or too many messages', async () => {
    const malformed = await join(await sessionCookie(c));
    malformed.send('{not json');
    expect(await malformed.closed).toBe(1008);
    const unknown = await join(await sessionCookie(c));
    unknown.send({ type: 'speak-as', user: a.id });
    expect(await unknown.closed).toBe(1008);
    const big = await join(await sessionCookie(c));
    big.send({ type: 'view', view: 'x'.repeat(MAX_ROOM_MESSAGE) });
    expect(await big.closed).toBe(1009);
    const chatty = await join(await sessionCookie(c));
    for (let i = 0; i <= ROOM_RATE.messages; i++) chatty.send({ type: 'ping' });
    expect(await chatty.closed).toBe(1008);
  });

  it('closes the socket of a revoked grant, a disabled account and an ended session when the room checks', async () => {
    const revoked = await addUser('viewer');
    const disabled = await addUser('viewer');
    const ended = await addUser('viewer');
    const kept = await addUser('viewer');
    for (const u of [revoked, disabled, ended, kept]) await grant(u, dataset.id);
    const clients = await Promise.all([revoked, disabled, ended, kept].map(async (u) => join(await sessionCookie(u))));
    await env.DB.prepare('DELETE FROM dataset_grants WHERE user_id = ?').bind(revoked.id).run();
    await env.DB.prepare('UPDATE users SET disabled = 1 WHERE id = ?').bind(disabled.id).run();
    await env.DB.prepare('DELETE FROM sessions WHERE user_id = ?').bind(ended.id).run();
    // What the alarm runs every few seconds while anyone is in.
    expect(await env.ROOM.getByName(dataset.id).revalidate()).toBe(3);
    expect(await Promise.all(clients.slice(0, 3).map((client) => client.closed))).toEqual([4003, 4003, 4003]);
    const still = clients[3]!;
    still.send({ type: 'ping' });
    await still.next('pong');
    still.ws.close(1000, 'bye');
  });

  it(`checks sessions past one batch of ${REVALIDATE_BATCH}: each is judged by its own rows`, async () => {
    const users = await Promise.all(Array.from({ length: REVALIDATE_BATCH + 2 }, () => addUser('viewer')));
    for (const u of users) await grant(u, dataset.id);
    const clients = await Promise.all(users.map(async (u) => join(await sessionCookie(u))));
    // The first of the first batch, and the last of the second, lose their grant.
    const revoked = [0, users.length - 1];
    for (const k of revoked) await env.DB.prepare('DELETE FROM dataset_grants WHERE user_id = ?').bind(users[k]!.id).run();
    expect(await env.ROOM.getByName(dataset.id).revalidate()).toBe(revoked.length);
    expect(await Promise.all(revoked.map((k) => clients[k]!.closed))).toEqual([4003, 4003]);
    const kept = clients[REVALIDATE_BATCH]!;
    kept.send({ type: 'ping' });
    await kept.next('pong');
    for (const [k, client] of clients.entries()) if (!revoked.includes(k)) client.ws.close(1000, 'bye');
  });

  it('closes the socket of a session idle past its 30 minutes: the room’s traffic keeps no one signed in', async () => {
    const idle = await addUser('viewer');
    const active = await addUser('viewer');
    for (const u of [idle, active]) await grant(u, dataset.id);
    const away = await join(await sessionCookie(idle));
    const here = await join(await sessionCookie(active));
    // Both talk to the room; only one person used a page (a call) within the half hour.
    for (const client of [away, here]) {
      client.send({ type: 'ping' });
      await client.next('pong');
    }
    await env.DB.prepare('UPDATE sessions SET last_seen_at = ? WHERE user_id = ?')
      .bind(Date.now() - IDLE_TIMEOUT_MS - 1, idle.id)
      .run();
    expect(await env.ROOM.getByName(dataset.id).revalidate()).toBe(1);
    expect(await away.closed).toBe(4003);
    here.send({ type: 'ping' });
    await here.next('pong');
    here.ws.close(1000, 'bye');
  });

  it('takes at most MAX_SOCKETS_PER_USER sockets of one account; others still get in', async () => {
    const greedy = await addUser('viewer');
    await grant(greedy, dataset.id);
    const cookie = await sessionCookie(greedy);
    const open = [];
    for (let i = 0; i < MAX_SOCKETS_PER_USER; i++) open.push(await join(cookie));
    const refused = await call('GET', `/api/datasets/${dataset.id}/room`, { cookie, headers: { Upgrade: 'websocket' } });
    expect(refused.status).toBe(429);
    expect((await refused.json<{ error: { code: string } }>()).error.code).toBe('too_many_sockets');
    const other = await join(await sessionCookie(c));
    await other.next('welcome');
    // One closed, one more may come.
    open[0]!.ws.close(1000, 'tab closed');
    await open[0]!.closed;
    open.push(await join(cookie));
    for (const client of [...open.slice(1), other]) client.ws.close(1000, 'bye');
  });

  it('keeps checking when a check fails: the alarm is set again even though revalidation threw', async () => {
    const reader = await addUser('viewer');
    await grant(reader, dataset.id);
    const client = await join(await sessionCookie(reader));
    await client.next('welcome');
    const room = env.ROOM.getByName(dataset.id);
    await env.DB.exec('ALTER TABLE sessions RENAME TO sessions_away');
    try {
      // As when the alarm fires: the one that was set is spent, then the alarm handler runs.
      await expect(
        runInDurableObject(room, async (instance: ReadingRoom, state) => {
          await state.storage.deleteAlarm();
          await instance.alarm();
        }),
      ).rejects.toThrow();
    } finally {
      await env.DB.exec('ALTER TABLE sessions_away RENAME TO sessions');
    }
    expect(await runInDurableObject(room, (_instance, state) => state.storage.getAlarm())).not.toBeNull();
    client.ws.close(1000, 'bye');
  });

  it('after a reconnect a reader misses nothing and gets nothing twice: the next push shows the gap, the cursor fills it', async () => {
    const cookie = await sessionCookie(b);
    const author = await sessionCookie(a);
    const make = async (label: string) => {
      const id = crypto.randomUUID();
      expect(
        (
          await call('POST', `/api/datasets/${dataset.id}/marks`, {
            cookie: author,
            body: { id, kind: 'point', points: [[2, 2, 0]], label, colour: '#00ff00' },
          })
        ).status,
      ).toBe(201);
      return id;
    };
    const first = await join(cookie);
    const seen = first.next('marks', (m) => m.marks.some((k) => k.label === 'before'));
    await make('before');
    const cursor = (await seen).cursor;
    first.ws.close(1000, 'network lost');
    const missed = await make('while away');
    const again = await join(cookie);
    const pushed = again.next('marks', (m) => m.marks.some((k) => k.label === 'after'));
    const later = await make('after');
    const push = await pushed;
    // The push follows an event this reader never saw: applying it alone would lose "while away".
    expect(push.after).toBeGreaterThan(cursor);
    const caught = await (await call('GET', `/api/datasets/${dataset.id}/marks?after=${cursor}`, { cookie })).json<{
      marks: Array<{ id: string }>;
      cursor: number;
    }>();
    expect(caught.marks.map((m) => m.id)).toEqual([missed, later]);
    expect(caught.cursor).toBe(push.cursor);
    again.ws.close(1000, 'bye');
  });

  it('checks by itself while anyone is in: the room’s alarm closes a revoked reader’s socket and comes again', async () => {
    const reader = await addUser('viewer');
    await grant(reader, dataset.id);
    const client = await join(await sessionCookie(reader));
    await client.next('welcome');
    await env.DB.prepare('DELETE FROM dataset_grants WHERE user_id = ?').bind(reader.id).run();
    const room = env.ROOM.getByName(dataset.id);
    // The alarm a first guest set runs (true: there was one), closes the socket, and is set again
    // while others remain.
    expect(await runDurableObjectAlarm(room)).toBe(true);
    expect(await client.closed).toBe(4003);
  });
});
