import { IDLE_HEADER } from '../../../contracts/idle';

/**
 * The person's activity on this page, for the session's idle timeout: every API call says how long
 * ago the person last used the page (a key, a click, a touch, the wheel, the pointer moving), so a
 * page's own polls keep nothing alive once the person has gone (30 minutes, as the Worker counts).
 * While the person works without calls (reading slices, filling a form), an input after a quiet
 * minute sends one cheap call so that the session knows.
 */
/** After this long without an API call, a person's input sends one (the Worker writes its timer at most once a minute). */
export const KEEP_ALIVE_MS = 60_000;

export interface ActivityClock {
  /** Seconds since the person's last input (0 at the page's start). */
  idleSeconds(now: number): number;
  /** A person's input at `now`; true when a keep-alive call is due (none for KEEP_ALIVE_MS). */
  input(now: number): boolean;
  /** An API call was sent at `now`. */
  called(now: number): void;
}

/** The clock as pure state (times in ms, from any monotonic source). */
export function createActivityClock(start: number): ActivityClock {
  let lastInput = start;
  let lastCall = start;
  return {
    idleSeconds: (now) => Math.max(0, Math.floor((now - lastInput) / 1000)),
    input(now) {
      lastInput = now;
      if (now - lastCall < KEEP_ALIVE_MS) return false;
      lastCall = now;
      return true;
    },
    called(now) {
      lastCall = now;
    },
  };
}

const INPUTS = ['pointerdown', 'pointermove', 'keydown', 'wheel', 'touchstart'] as const;
let clock: ActivityClock | null = null;

/** This page's clock, listening to the person's input from the first call (nothing to install in Node). */
function pageClock(): ActivityClock | null {
  if (clock || typeof window === 'undefined') return clock;
  const page = createActivityClock(performance.now());
  clock = page;
  const onInput = () => {
    if (page.input(performance.now()))
      void fetch('/api/session', { headers: { Accept: 'application/json', [IDLE_HEADER]: '0' }, credentials: 'same-origin' }).catch(
        () => undefined,
      );
  };
  for (const type of INPUTS) window.addEventListener(type, onInput, { capture: true, passive: true });
  return page;
}

/** The header every API call carries (and the call noted, for the keep-alive). */
export function activityHeaders(): Record<string, string> {
  const page = pageClock();
  if (!page) return {};
  const now = performance.now();
  page.called(now);
  return { [IDLE_HEADER]: String(page.idleSeconds(now)) };
}
