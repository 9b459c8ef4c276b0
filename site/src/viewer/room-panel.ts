import type { RoomChange, RoomMarksMessage, RoomPerson } from '../../../contracts/api/room';
import { joinRoom, type Room } from './room';
import { byId } from '../ui/dom';

export interface RoomPanelOptions {
  datasetId: string;
  /** Marks or feedback changed in the room: the page asks what changed after its cursor. */
  changed(what: RoomChange): void;
  /** A change of marks the room pushed. */
  marks(change: RoomMarksMessage): void;
  /** Shows a view the followed presenter shared. */
  applyView(view: string): void;
  /** Where the reader's own input happens (the views): any of it leaves follow mode. */
  input: HTMLElement;
}

/**
 * "Review together" in the viewer: who is here (each with their colour), present my view, follow a
 * presenter (their camera, crosshair, layout, transfer function and windows track the presenter's),
 * and the reader's own input leaves follow mode and says so. The presenter sees who follows.
 */
export function mountRoomPanel(options: RoomPanelOptions): { room: Room; shareView(view: string): void } {
  const present = byId<HTMLButtonElement>('present');
  const list = byId<HTMLUListElement>('people');
  const followState = byId('follow-state');
  let people: readonly RoomPerson[] = [];
  let following: string | null = null;
  let presenting = false;
  let applying = false;

  const nameOf = (id: string | null) => people.find((p) => p.id === id)?.username ?? 'someone';
  const setFollowing = (id: string | null, why = '') => {
    const before = following;
    following = id;
    room.follow(id);
    followState.textContent = id
      ? `Following ${nameOf(id)}: your views show what they see. Any move of your own stops following.`
      : before
        ? `You stopped following ${nameOf(before)}${why}.`
        : '';
    draw();
  };

  const draw = () => {
    const me = room.you;
    list.replaceChildren(
      ...people.map((p) => {
        const item = document.createElement('li');
        const dot = document.createElement('span');
        dot.className = 'swatch';
        dot.style.background = p.colour;
        dot.setAttribute('aria-hidden', 'true');
        const followers = people.filter((q) => q.following === p.id).map((q) => q.username);
        const words = [
          p.username,
          p.id === me ? '(you)' : '',
          p.presenting ? 'presenting' : '',
          p.presenting && followers.length ? `followed by ${followers.join(', ')}` : '',
          p.following ? `follows ${nameOf(p.following)}` : '',
        ]
          .filter(Boolean)
          .join(' · ');
        item.append(dot, ` ${words} `);
        if (p.presenting && p.id !== me) {
          const b = document.createElement('button');
          b.type = 'button';
          const on = following === p.id;
          b.textContent = on ? `Stop following ${p.username}` : `Follow ${p.username}`;
          b.addEventListener('click', () => setFollowing(on ? null : p.id));
          item.append(b);
        }
        return item;
      }),
    );
  };

  const room = joinRoom(options.datasetId, {
    changed: options.changed,
    marks: options.marks,
    presence(next) {
      people = next;
      if (following && !people.some((p) => p.id === following && p.presenting)) {
        const gone = following;
        following = null;
        followState.textContent = `${nameOf(gone)} stopped presenting.`;
      }
      draw();
    },
    view(view) {
      applying = true;
      try {
        options.applyView(view);
      } finally {
        applying = false;
      }
    },
    refused(reason) {
      followState.textContent = reason;
    },
    state(_state, detail) {
      byId('room-state').textContent = detail;
    },
  });

  present.addEventListener('click', () => {
    presenting = !presenting;
    present.setAttribute('aria-pressed', String(presenting));
    present.textContent = presenting ? 'Stop presenting' : 'Present my view';
    if (presenting && following) setFollowing(null);
    room.present(presenting);
  });

  // The reader's own hand on the views (not the presenter's view arriving) leaves follow mode.
  for (const type of ['pointerdown', 'wheel', 'keydown'] as const) {
    options.input.addEventListener(
      type,
      () => {
        if (following && !applying) setFollowing(null, ' (you moved the view)');
      },
      { capture: true, passive: true },
    );
  }

  return {
    room,
    shareView(view) {
      if (presenting) room.shareView(view);
    },
  };
}
