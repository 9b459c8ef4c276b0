/**
 * The 3D view's input element: pointers (through the pure gesture model), the wheel and keys,
 * each turned into camera actions, the page's right-drag and clicks.
 */
import { keyAction, type CameraAction } from '../interaction';
import { NO_GESTURE, pointerDown, pointerMove, pointerUp, type GestureOutcome } from '../pointer-gestures';

export interface ViewInputHandlers {
  act(action: CameraAction): void;
  rightDrag?: ((drag: { dx: number; dy: number; start: boolean }) => void) | undefined;
  /** A click, in CSS pixels from the element's top-left. */
  click?: ((x: number, y: number) => void) | undefined;
}

export function bindViewInput(input: HTMLElement, on: ViewInputHandlers): void {
  let gestures = NO_GESTURE;
  const follow = (outcome: GestureOutcome) => {
    gestures = outcome.state;
    for (const action of outcome.actions) on.act(action);
    if (outcome.rightDrag) on.rightDrag?.(outcome.rightDrag);
    if (outcome.click && on.click) {
      const box = input.getBoundingClientRect();
      on.click(outcome.click.x - box.left, outcome.click.y - box.top);
    }
  };
  const sample = (e: PointerEvent) => ({ id: e.pointerId, x: e.clientX, y: e.clientY });
  input.addEventListener('pointerdown', (e) => {
    try {
      input.setPointerCapture(e.pointerId);
    } catch {
      // Not an active pointer (a synthetic event): dragging still works while over the canvas.
    }
    follow(pointerDown(gestures, sample(e), e.button));
  });
  input.addEventListener('pointermove', (e) => follow(pointerMove(gestures, sample(e), e.buttons, e.shiftKey)));
  input.addEventListener('pointerup', (e) => follow(pointerUp(gestures, sample(e), false)));
  input.addEventListener('pointercancel', (e) => follow(pointerUp(gestures, sample(e), true)));
  input.addEventListener(
    'wheel',
    (e) => {
      e.preventDefault();
      on.act({ kind: 'zoom', factor: Math.exp(-e.deltaY / 500) });
    },
    { passive: false },
  );
  input.addEventListener('keydown', (e) => {
    const action = keyAction(e.key, e.shiftKey);
    if (!action) return;
    e.preventDefault();
    on.act(action);
  });
  input.addEventListener('contextmenu', (e) => e.preventDefault());
  if (!input.hasAttribute('tabindex')) input.tabIndex = 0;
  input.style.touchAction = 'none';
}
