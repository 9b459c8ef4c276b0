/**
 * The rotation handles on a slice view's crosshair lines: dragging one (or its arrow keys) turns
 * the other two planes about this view's normal through the crosshair, for oblique and
 * double-oblique reading. The view itself does not turn on the screen; only its lines do.
 */
import type { Vec3 } from '../../../contracts/montage';
import { angleAbout, type PlaneAxes } from '../raycaster/slice-geometry';

/** What a handle asks of its view. */
export interface PlaneHandleHost {
  /** The view's axes now and the crosshair's place in it (CSS pixels from its top-left), or null without a volume. */
  place(): { axes: PlaneAxes; cross: { x: number; y: number } } | null;
  /** Turns the planes by `radians` about a patient axis (right-handed). */
  turn(axis: Vec3, radians: number): void;
}

/** Degrees an arrow key turns the planes (ten with Shift): right and up clockwise on the screen. */
const KEY_DEGREES: Readonly<Record<string, number>> = { ArrowRight: 1, ArrowUp: 1, ArrowLeft: -1, ArrowDown: -1 };

/** A screen direction (x right, y down) in the view's plane, in patient mm. */
const patientDirection = (axes: PlaneAxes, x: number, y: number): Vec3 =>
  [0, 1, 2].map((k) => axes.right[k]! * x - axes.up[k]! * y) as Vec3;

/** The angle about the view's normal from one screen direction to another. */
function turnBetween(axes: PlaneAxes, from: { x: number; y: number }, to: { x: number; y: number }): number {
  return angleAbout(axes.normal, patientDirection(axes, from.x, from.y), patientDirection(axes, to.x, to.y));
}

export function bindPlaneHandle(handle: HTMLButtonElement, view: HTMLElement, host: PlaneHandleHost): void {
  let last: { x: number; y: number } | null = null;
  const offset = (ev: PointerEvent) => {
    const place = host.place();
    if (!place) return null;
    const box = view.getBoundingClientRect();
    return { place, at: { x: ev.clientX - box.left - place.cross.x, y: ev.clientY - box.top - place.cross.y } };
  };
  handle.addEventListener('pointerdown', (ev) => {
    // The view's own input (crosshair, window) never sees a handle's drag.
    ev.stopPropagation();
    ev.preventDefault();
    handle.focus();
    try {
      handle.setPointerCapture(ev.pointerId);
    } catch {
      // A synthetic event: the drag still works while over the handle.
    }
    last = offset(ev)?.at ?? null;
  });
  handle.addEventListener('pointermove', (ev) => {
    ev.stopPropagation();
    const now = last && offset(ev);
    if (!last || !now || Math.hypot(now.at.x, now.at.y) < 3) return;
    host.turn(now.place.axes.normal, turnBetween(now.place.axes, last, now.at));
    last = now.at;
  });
  const end = (ev: Event) => {
    ev.stopPropagation();
    last = null;
  };
  handle.addEventListener('pointerup', end);
  handle.addEventListener('pointercancel', end);
  handle.addEventListener('dblclick', (ev) => ev.stopPropagation());
  handle.addEventListener('keydown', (ev) => {
    const degrees = KEY_DEGREES[ev.key];
    const place = degrees ? host.place() : null;
    if (!degrees || !place) return;
    ev.preventDefault();
    ev.stopPropagation();
    // Clockwise on the screen (y down) by the key's degrees, as the same turn in patient space.
    const a = ((ev.shiftKey ? 10 : 1) * degrees * Math.PI) / 180;
    host.turn(place.axes.normal, turnBetween(place.axes, { x: 1, y: 0 }, { x: Math.cos(a), y: Math.sin(a) }));
  });
}
