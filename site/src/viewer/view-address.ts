/**
 * The address fragment always holds the current view (shareable, restored on reload): written a
 * quarter of a second after the last change, at once when asked, and read back when it changes
 * from outside (a pasted link, the back button).
 */
import { decodeViewState, encodeViewState, ViewStateError, type SegmentationView, type ViewState } from '../../../contracts/view-state';
import type { InteractiveView } from '../raycaster/dom/interactive-view';
import type { Workspace } from './workspace';
import { isStandard } from '../raycaster/slice-geometry';

/** The whole view as data: the 3D view's camera and parameters, the workspace's own state, the segmentation layer. */
export function viewStateOf(view: InteractiveView, workspace: Workspace | null, segmentation: SegmentationView | null = null): ViewState {
  const { camera, params } = view.renderer;
  const base = {
    camera,
    tf: view.transferFunction,
    mode: params.mode,
    lighting: params.lighting,
    clip: params.clip,
    stepVoxels: params.stepVoxels,
    window: params.window,
  };
  if (!workspace) return base;
  const { layout, crosshair, windows, nearest, thick, rotation } = workspace.state;
  return {
    ...base,
    workspace: {
      ...layout,
      crosshair,
      windows,
      nearest,
      thick,
      ...(isStandard(rotation) ? {} : { rotation }),
      ...(workspace.prior.pane ? { prior: workspace.prior.pane.state } : {}),
    },
    ...(segmentation ? { segmentation } : {}),
  };
}

export interface ViewAddress {
  /** The view changed: the address follows shortly. */
  changed(): void;
  /** Writes the address now. */
  write(): void;
  /** Applies the address's view, if it holds one; false when it holds none or cannot be read (`problem` then says why). */
  restore(apply: (state: ViewState) => void): boolean;
  /** After a link that could not be read: the message, for the status line. */
  readonly problem: string | null;
  /** From now on, an address changed from outside is applied. */
  follow(apply: (state: ViewState) => void): void;
}

const WRITE_AFTER_MS = 250;

export function createViewAddress(current: () => ViewState): ViewAddress {
  let writing = false;
  let timer: ReturnType<typeof setTimeout> | undefined;
  let problem: string | null = null;
  const write = () => {
    clearTimeout(timer);
    try {
      writing = true;
      history.replaceState(null, '', `#${encodeViewState(current())}`);
    } catch (err) {
      if (!(err instanceof ViewStateError)) throw err;
    } finally {
      writing = false;
    }
  };
  const restore = (apply: (state: ViewState) => void) => {
    if (location.hash.length <= 1) return false;
    try {
      apply(decodeViewState(location.hash));
      return true;
    } catch (err) {
      if (!(err instanceof ViewStateError)) throw err;
      problem = `This link's view could not be read (${err.message}); showing the default view.`;
      return false;
    }
  };
  return {
    changed() {
      clearTimeout(timer);
      timer = setTimeout(write, WRITE_AFTER_MS);
    },
    write,
    restore,
    get problem() {
      return problem;
    },
    follow(apply) {
      window.addEventListener('hashchange', () => {
        if (!writing) restore(apply);
      });
    },
  };
}
