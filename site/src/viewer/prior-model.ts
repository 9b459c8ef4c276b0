/**
 * Today's study beside a prior of the same patient, as pure functions: the point the prior shows
 * for today's crosshair (the scanners' frames taken as aligned, a manual offset correcting a
 * shifted prior, and with scrolling unlinked the prior's place along its normal held), the way
 * back from the prior to today's crosshair, and the choices a reader is offered.
 */
import type { Vec3 } from '../../../contracts/montage';
import type { DatasetGroup } from '../../../contracts/api/groups';
import type { PriorView } from '../../../contracts/view-types';

export type PriorState = PriorView;

const dot = (a: readonly number[], b: readonly number[]) => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;

/**
 * The patient point (the prior's frame) that the prior shows for today's crosshair: the
 * crosshair plus the offset; with scrolling unlinked (`held`: mm along the prior plane's normal),
 * that point moved along the normal to where the prior was left.
 */
export function priorPoint(crosshair: Vec3, offset: Vec3, normal: Vec3, held: number | null): Vec3 {
  const p: Vec3 = [crosshair[0] + offset[0], crosshair[1] + offset[1], crosshair[2] + offset[2]];
  if (held === null) return p;
  const along = held - dot(p, normal);
  return [p[0] + along * normal[0], p[1] + along * normal[1], p[2] + along * normal[2]];
}

/** Today's crosshair for a point picked in the prior: the offset taken back off (in-plane; along the normal too when linked). */
export function todayPoint(p: Vec3, offset: Vec3, crosshair: Vec3, normal: Vec3, linked: boolean): Vec3 {
  const today: Vec3 = [p[0] - offset[0], p[1] - offset[1], p[2] - offset[2]];
  if (linked) return today;
  // Unlinked: a click in the prior moves today's crosshair in the plane only, not along the normal.
  const along = dot(crosshair, normal) - dot(today, normal);
  return [today[0] + along * normal[0], today[1] + along * normal[1], today[2] + along * normal[2]];
}

/**
 * The offset that keeps the prior where it is when scrolling is linked again: the held place
 * along the normal folded into the offset.
 */
export function relinkedOffset(crosshair: Vec3, offset: Vec3, normal: Vec3, held: number): Vec3 {
  const shown = priorPoint(crosshair, offset, normal, held);
  return [shown[0] - crosshair[0], shown[1] - crosshair[1], shown[2] - crosshair[2]];
}

/** A member's name for the reader: the admin's label and study date. */
export const memberName = (m: { label: string; date: string }) => `${m.label} (${m.date})`;

/** The members a reader may open beside the current study (the others of the group they may see). */
export function priorChoices(group: DatasetGroup): DatasetGroup['members'] {
  return group.members.some((m) => m.current) ? group.members.filter((m) => !m.current) : [];
}
