import type { RoomChange, RoomClientMessage, RoomMarksMessage, RoomPerson, RoomServerMessage } from '../../../contracts/api/room';

/** How the page hears of changes: live through the room, or by polling when the room cannot be reached. */
export type RoomState = 'connecting' | 'live' | 'polling';

export interface RoomHandlers {
  /** Marks or feedback changed: ask the API what changed after the page's cursor. */
  changed(what: RoomChange): void;
  /** A change of marks, pushed (without this handler, a push counts as "marks changed"). */
  marks?(change: RoomMarksMessage): void;
  presence?(people: readonly RoomPerson[], you: string): void;
  /** The presenter this page follows shared a view. */
  view?(view: string, from: string): void;
  refused?(reason: string): void;
  state(state: RoomState, detail: string): void;
}

export interface Room {
  readonly you: string | null;
  present(on: boolean): void;
  follow(presenter: string | null): void;
  /** Shares this page's view with its followers (only while presenting; at most every VIEW_MS). */
  shareView(view: string): void;
  close(): void;
}

/** The presenter's view is sent at most this often (the room allows 12 messages a second). */
export const VIEW_MS = 150;
/** Waits between reconnection attempts, then the longest wait. */
export const RECONNECT_MS = [1000, 2000, 5000, 10_000, 30_000];

/**
 * The page's connection to a dataset's reading room. It reconnects with growing waits; when the
 * room could never be reached (a proxy that refuses WebSockets), the page keeps polling, as it
 * always can, and says so. After each (re)connection it reports "changed" for both kinds, so the
 * page catches up by its cursors on what it missed while away.
 */
export function joinRoom(datasetId: string, handlers: RoomHandlers): Room {
  let socket: WebSocket | null = null;
  let you: string | null = null;
  let attempts = 0;
  let everOpen = false;
  let closed = false;
  let presenting = false;
  let following: string | null = null;
  let pendingView: string | null = null;
  let viewTimer: ReturnType<typeof setTimeout> | undefined;
  let lastView = 0;
  const url = () =>
    `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/api/datasets/${encodeURIComponent(datasetId)}/room`;
  const send = (message: RoomClientMessage) => {
    if (socket?.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
  };

  const connect = () => {
    if (closed) return;
    handlers.state('connecting', everOpen ? 'Reconnecting to the live room…' : 'Joining the live room…');
    let ws: WebSocket;
    try {
      ws = new WebSocket(url());
    } catch {
      return retry();
    }
    socket = ws;
    ws.addEventListener('open', () => {
      attempts = 0;
      everOpen = true;
      handlers.state('live', 'Live: changes arrive as they happen.');
      if (presenting) send({ type: 'present', on: true });
      if (following) send({ type: 'follow', presenter: following });
      handlers.changed('marks');
      handlers.changed('feedback');
      handlers.changed('verdicts');
    });
    ws.addEventListener('message', (event) => {
      let m: RoomServerMessage;
      try {
        m = JSON.parse(String(event.data)) as RoomServerMessage;
      } catch {
        return;
      }
      if (m.type === 'welcome') you = m.you;
      else if (m.type === 'changed') handlers.changed(m.what);
      else if (m.type === 'marks') (handlers.marks ?? (() => handlers.changed('marks')))(m);
      else if (m.type === 'presence') {
        // A presenter who left or stopped is no longer followed.
        if (following && !m.people.some((p) => p.id === following && p.presenting)) following = null;
        handlers.presence?.(m.people, you ?? '');
      } else if (m.type === 'view' && m.from === following) handlers.view?.(m.view, m.from);
      else if (m.type === 'refused') handlers.refused?.(m.reason);
    });
    ws.addEventListener('close', (event) => {
      if (socket === ws) socket = null;
      // Closed for good by the room (no longer allowed): no point in knocking again.
      if (event.code === 4003) {
        closed = true;
        handlers.state('polling', 'The live room closed: you may no longer see this study, or your session ended.');
        return;
      }
      retry();
    });
  };

  const retry = () => {
    if (closed) return;
    const wait = RECONNECT_MS[Math.min(attempts, RECONNECT_MS.length - 1)]!;
    attempts++;
    if (!everOpen && attempts >= 2)
      handlers.state('polling', 'Live updates are not available on this network; the page checks for changes every 2 seconds instead.');
    setTimeout(connect, wait);
  };

  const flushView = () => {
    viewTimer = undefined;
    if (pendingView === null || !presenting) return;
    send({ type: 'view', view: pendingView });
    lastView = Date.now();
    pendingView = null;
  };

  connect();
  return {
    get you() {
      return you;
    },
    present(on) {
      presenting = on;
      send({ type: 'present', on });
    },
    follow(presenter) {
      following = presenter;
      send({ type: 'follow', presenter });
    },
    shareView(view) {
      if (!presenting) return;
      pendingView = view;
      if (viewTimer) return;
      viewTimer = setTimeout(flushView, Math.max(0, VIEW_MS - (Date.now() - lastView)));
    },
    close() {
      closed = true;
      socket?.close(1000, 'page closed');
    },
  };
}
