import { DurableObject } from 'cloudflare:workers';
import {
  MAX_ROOM_MESSAGE,
  MAX_SOCKETS_PER_USER,
  ROOM_RATE,
  RoomClientMessage,
  type RoomChange,
  type RoomPerson,
  type RoomServerMessage,
} from '../../../contracts/api/room';
import { mayReadDataset } from '../auth/policy';
import { sessionLive } from '../auth/sessions';
import { sessionWithUserStatement, type SessionWithUser } from '../db/sessions';
import { accessOf, datasetAccessStatement } from '../db/grants';
import { markFor, type MarkRow } from '../db/marks';

/** Who a socket is: set by the Worker from the session at the upgrade, never from a message. */
export interface Guest {
  id: string;
  userId: string;
  username: string;
  tokenHash: string;
  datasetId: string;
  colour: string;
  presenting: boolean;
  following: string | null;
  /** Rate limiting: messages in the current window and when it started. */
  window: { start: number; count: number };
}

/** How often a room with people in it checks that each one may still be there. */
export const REVALIDATE_MS = 5_000;
/** Sessions a revalidation batch looks up (two statements each). */
export const REVALIDATE_BATCH = 50;

/** Whether a guest's session and grant still let them in: by the rules a request is judged by (loadSession, canSeeDataset). */
function allowedStill(session: SessionWithUser | undefined, access: { present: boolean; granted: boolean }, now: number): boolean {
  if (!session || session.disabled !== 0 || !sessionLive(session, now)) return false;
  return mayReadDataset(access, session.role, session.session_mfa === 1);
}

/** Close codes: policy (rate, size, malformed) and no longer allowed (session, grant, account). */
export const CLOSE_POLICY = 1008;
export const CLOSE_TOO_BIG = 1009;
export const CLOSE_REVOKED = 4003;

const COLOURS = ['#e6194b', '#3cb44b', '#4363d8', '#f58231', '#911eb4', '#42d4f4', '#f032e6', '#bfef45', '#469990', '#9a6324'];
/** A person's colour in the room: the same for a user everywhere, from their id. */
export function colourOf(userId: string): string {
  let h = 0;
  for (const c of userId) h = (Math.imul(h, 31) + c.charCodeAt(0)) >>> 0;
  return COLOURS[h % COLOURS.length]!;
}

/**
 * One reading room per dataset (a Durable Object named by the dataset id), on the WebSocket
 * Hibernation API: an idle room holds its sockets without running, so it costs nothing. The room
 * relays presence, the presenter's view to followers, and "marks/feedback changed" nudges that the
 * Worker sends after a change is committed to D1. While anyone is in, an alarm checks every few
 * seconds that each session, account and grant still holds, and closes the sockets that do not.
 */
export class ReadingRoom extends DurableObject<Env> {
  /** The Worker's upgrade, after it authorised the request; `X-Room-Guest` says who it is. */
  override async fetch(request: Request): Promise<Response> {
    const guest = JSON.parse(request.headers.get('X-Room-Guest') ?? 'null') as Guest | null;
    if (!guest || request.headers.get('Upgrade')?.toLowerCase() !== 'websocket')
      return new Response('expected a WebSocket upgrade', { status: 426 });
    if (this.ctx.getWebSockets(guest.userId).filter((ws) => ws.readyState === WebSocket.OPEN).length >= MAX_SOCKETS_PER_USER)
      return new Response('too many open views of this study', { status: 429 });
    const [client, server] = Object.values(new WebSocketPair()) as [WebSocket, WebSocket];
    this.ctx.acceptWebSocket(server, [guest.userId, guest.tokenHash]);
    server.serializeAttachment(guest);
    this.send(server, { type: 'welcome', you: guest.id });
    this.presence();
    if ((await this.ctx.storage.getAlarm()) === null) await this.ctx.storage.setAlarm(Date.now() + REVALIDATE_MS);
    return new Response(null, { status: 101, webSocket: client });
  }

  override async webSocketMessage(ws: WebSocket, message: string | ArrayBuffer): Promise<void> {
    const guest = ws.deserializeAttachment() as Guest;
    const size = typeof message === 'string' ? new TextEncoder().encode(message).length : message.byteLength;
    if (size > MAX_ROOM_MESSAGE) return ws.close(CLOSE_TOO_BIG, 'message too large');
    const now = Date.now();
    const window =
      now - guest.window.start >= ROOM_RATE.windowMs
        ? { start: now, count: 1 }
        : { start: guest.window.start, count: guest.window.count + 1 };
    if (window.count > ROOM_RATE.messages) return ws.close(CLOSE_POLICY, 'too many messages');
    guest.window = window;
    ws.serializeAttachment(guest);
    let parsed: RoomClientMessage;
    try {
      const result = RoomClientMessage.safeParse(JSON.parse(typeof message === 'string' ? message : new TextDecoder().decode(message)));
      if (!result.success) throw new Error('malformed');
      parsed = result.data;
    } catch {
      return ws.close(CLOSE_POLICY, 'malformed message');
    }
    if (parsed.type === 'ping') return this.send(ws, { type: 'pong' });
    if (parsed.type === 'present') {
      this.update(ws, { ...guest, presenting: parsed.on });
      // Those who followed a presenter who stops are left where they are, not following.
      if (!parsed.on)
        for (const other of this.guests())
          if (other.guest.following === guest.id) this.update(other.ws, { ...other.guest, following: null });
      return this.presence();
    }
    if (parsed.type === 'follow') {
      const presenter = parsed.presenter === null ? null : this.guests().find((g) => g.guest.id === parsed.presenter && g.guest.presenting);
      if (parsed.presenter !== null && !presenter) return this.send(ws, { type: 'refused', reason: 'That person is not presenting.' });
      this.update(ws, { ...guest, following: presenter ? presenter.guest.id : null });
      return this.presence();
    }
    // A view: only a presenter's is relayed, and only to those who follow them.
    if (!guest.presenting) return this.send(ws, { type: 'refused', reason: 'Present first to share your view.' });
    for (const other of this.guests())
      if (other.guest.following === guest.id) this.send(other.ws, { type: 'view', from: guest.id, view: parsed.view });
  }

  /** A reader left: the closing handshake is answered (so their page's socket ends now, not at a timeout), then the others hear it. */
  override async webSocketClose(ws: WebSocket, code: number, reason: string): Promise<void> {
    try {
      ws.close(code === 1005 || code === 1006 ? 1000 : code, reason);
    } catch {
      // Closed already.
    }
    this.leave(ws);
  }

  override async webSocketError(ws: WebSocket): Promise<void> {
    this.leave(ws);
  }

  /** From the Worker, after a change is committed to D1: everyone in the room hears of it. */
  async changed(what: RoomChange): Promise<number> {
    const guests = this.guests();
    for (const { ws } of guests) this.send(ws, { type: 'changed', what });
    return guests.length;
  }

  /** From the Worker, after a change of marks is committed: each reader gets it with their own `mine`. */
  async marksChanged(change: { after: number; cursor: number; rows: MarkRow[]; deleted: string[] }): Promise<number> {
    const guests = this.guests();
    for (const { ws, guest } of guests)
      this.send(ws, {
        type: 'marks',
        after: change.after,
        cursor: change.cursor,
        marks: change.rows.map((r) => markFor(r, guest.userId)),
        deleted: change.deleted,
      });
    return guests.length;
  }

  /**
   * Closes the sockets whose session ended (signed out, past its 12 hours, or idle past its 30
   * minutes: the room's own traffic is no one's activity), whose account was disabled or whose
   * grant went. Each session is looked up once, however many tabs it has open here, and all of them
   * in a few batches (REVALIDATE_BATCH sessions each) rather than two calls to D1 each: 50 readers'
   * hundred calls every five seconds held up the marks being written meanwhile.
   */
  async revalidate(now = Date.now()): Promise<number> {
    const guests = this.guests();
    const sessions = [...new Map(guests.map(({ guest }) => [guest.tokenHash, guest])).values()];
    const allowed = new Map<string, boolean>();
    const db = this.env.DB;
    for (let i = 0; i < sessions.length; i += REVALIDATE_BATCH) {
      const part = sessions.slice(i, i + REVALIDATE_BATCH);
      const results = await db.batch<unknown>(
        part.flatMap((g) => [sessionWithUserStatement(db, g.tokenHash), datasetAccessStatement(db, g.datasetId, g.userId)]),
      );
      part.forEach((guest, k) => {
        const session = results[2 * k]!.results[0] as SessionWithUser | undefined;
        const access = accessOf(results[2 * k + 1]!.results[0] as { present: number; granted: number } | undefined);
        allowed.set(guest.tokenHash, allowedStill(session, access, now));
      });
    }
    let closed = 0;
    for (const { ws, guest } of guests) {
      if (allowed.get(guest.tokenHash)) continue;
      ws.close(CLOSE_REVOKED, 'no longer allowed');
      this.leave(ws);
      closed++;
    }
    return closed;
  }

  /** Checks everyone, and comes again while anyone is in, even when a check fails (a D1 hiccup must not end the checking). */
  override async alarm(): Promise<void> {
    try {
      await this.revalidate();
    } finally {
      if (this.guests().length) await this.ctx.storage.setAlarm(Date.now() + REVALIDATE_MS);
    }
  }

  private guests(): Array<{ ws: WebSocket; guest: Guest }> {
    return this.ctx
      .getWebSockets()
      .filter((ws) => ws.readyState === WebSocket.OPEN)
      .map((ws) => ({ ws, guest: ws.deserializeAttachment() as Guest }));
  }

  private update(ws: WebSocket, guest: Guest): void {
    ws.serializeAttachment(guest);
  }

  private leave(ws: WebSocket): void {
    const gone = (ws.deserializeAttachment() as Guest | null)?.id;
    for (const other of this.guests())
      if (other.ws !== ws && other.guest.following === gone) this.update(other.ws, { ...other.guest, following: null });
    this.presence(ws);
  }

  private presence(without?: WebSocket): void {
    const guests = this.guests().filter((g) => g.ws !== without);
    const people: RoomPerson[] = guests.map(({ guest }) => ({
      id: guest.id,
      username: guest.username,
      colour: guest.colour,
      presenting: guest.presenting,
      following: guest.following,
    }));
    for (const { ws } of guests) this.send(ws, { type: 'presence', people });
  }

  private send(ws: WebSocket, message: RoomServerMessage): void {
    try {
      ws.send(JSON.stringify(message));
    } catch {
      // A socket closing as we speak: its close handler tells the others.
    }
  }
}
