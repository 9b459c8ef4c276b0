import { decodeViewState, encodeViewState, ViewStateError, type ViewState } from '../../../contracts/view-state';

/** Messages between linked viewers of one browser: the sender, the study and the view as text. */
interface LinkMessage {
  from: string;
  dataset: string;
  view: string;
}

/**
 * "Link windows": viewers of the same study in other windows or tabs of this browser follow
 * each other's camera, crosshair, slices and windows (BroadcastChannel; no server). The transfer
 * function and layout are kept as each window has them.
 */
export function linkWindows(
  checkbox: HTMLInputElement,
  dataset: string,
  view: { current(): ViewState; apply(state: ViewState): void },
): { send(): void } {
  const me = crypto.randomUUID();
  const channel = typeof BroadcastChannel === 'undefined' ? null : new BroadcastChannel('tessera-link');
  if (!channel) checkbox.disabled = true;
  let applying = false;
  channel?.addEventListener('message', (e: MessageEvent<LinkMessage>) => {
    const m = e.data;
    if (!checkbox.checked || !m || m.from === me || m.dataset !== dataset || typeof m.view !== 'string') return;
    let theirs: ViewState;
    try {
      theirs = decodeViewState(m.view);
    } catch (err) {
      if (err instanceof ViewStateError) return;
      throw err;
    }
    const mine = view.current();
    // Their camera, crosshair and windows; my own layout, transfer function and rendering.
    const next: ViewState = { ...mine, camera: theirs.camera };
    if (mine.workspace && theirs.workspace)
      next.workspace = { ...mine.workspace, crosshair: theirs.workspace.crosshair, windows: theirs.workspace.windows };
    applying = true;
    try {
      view.apply(next);
    } finally {
      applying = false;
    }
  });
  return {
    send() {
      if (!channel || !checkbox.checked || applying) return;
      try {
        channel.postMessage({ from: me, dataset, view: encodeViewState(view.current()) } satisfies LinkMessage);
      } catch (err) {
        if (!(err instanceof ViewStateError)) throw err;
      }
    },
  };
}
