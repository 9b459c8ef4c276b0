/**
 * Right-drag on the 3D view: window/level on the transfer function in composite mode, on the grey
 * window otherwise, measured from where the drag started (so it never drifts).
 */
import type { InteractiveView } from '../raycaster/dom/interactive-view';
import type { TransferFunction, ValueDomain } from '../raycaster/transfer-function';
import { dragWindow, dragWindowLevel } from './tf-editor-model';

export interface WindowLevelTarget {
  /** A transfer function set by the drag (the editor shows it). */
  showTransferFunction(tf: TransferFunction): void;
  /** The view changed by hand. */
  markCustom(): void;
}

/** The right-drag handler for a view over values in `domain`. */
export function windowLevelDrag(
  view: InteractiveView,
  domain: ValueDomain,
  target: WindowLevelTarget,
): (drag: { dx: number; dy: number; start: boolean }) => void {
  let drag: { tf: TransferFunction; window: [number, number]; dx: number; dy: number } | null = null;
  return ({ dx, dy, start }) => {
    if (start) {
      drag = { tf: view.transferFunction, window: view.renderer.params.window, dx: 0, dy: 0 };
      return;
    }
    if (!drag) return;
    drag.dx += dx;
    drag.dy += dy;
    if (view.renderer.params.mode === 'composite') {
      const tf = dragWindowLevel(drag.tf, drag.dx, drag.dy, domain);
      view.setTransferFunction(tf);
      target.showTransferFunction(tf);
    } else {
      view.setParams({ window: dragWindow(drag.window, drag.dx, drag.dy) });
      target.markCustom();
    }
  };
}
