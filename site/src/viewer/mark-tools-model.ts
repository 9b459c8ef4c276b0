/**
 * The marks' drawing tools as a pure model: which clicks, drags and keys make a ruler, an ellipse
 * region or a polygon, what is drawn meanwhile (the draft), what the panel says, and when a mark is
 * ready to save. The DOM side (marks-panel.ts) feeds it events and carries out its outcomes.
 */
import type { Mark, MarkKind } from '../../../contracts/api/marks';
import type { Vec3 } from '../../../contracts/montage';
import type { SlicePlane } from '../raycaster/slice-geometry';
import { rulerLength } from './marks-model';

/** What is drawn while a mark is being made. */
export type Draft = Pick<Mark, 'kind' | 'points' | 'plane' | 'colour'>;

export interface ToolState {
  /** A ruler or region being dragged: where it started. */
  start: { plane: SlicePlane; p: Vec3 } | null;
  /** A polygon being drawn: its plane and corners so far. */
  corners: { plane: SlicePlane; points: Vec3[] } | null;
  draft: Draft | null;
}

export const IDLE: ToolState = { start: null, corners: null, draft: null };

/** A mark ready to be saved. */
export interface MarkToSave {
  kind: MarkKind;
  points: Vec3[];
  plane: SlicePlane | null;
}

/** The tool's next state, and what the panel does: save a mark, say something (a status line), or neither. */
export interface ToolOutcome {
  state: ToolState;
  save?: MarkToSave;
  status?: string;
}

/** How close (CSS pixels) a click must come to a polygon's first corner to close it. */
export const CLOSE_POLYGON_PX = 8;

/** A button press at a patient point on a plane with this tool chosen. `pixelsBetween` measures two points on that plane's view (null: not shown). */
export function press(
  state: ToolState,
  kind: MarkKind,
  plane: SlicePlane,
  p: Vec3,
  colour: string,
  pixelsBetween: (a: Vec3, b: Vec3) => number | null,
): ToolOutcome {
  if (kind === 'polygon') return pressPolygon(state, plane, p, colour, pixelsBetween);
  if (kind === 'point') return { state, save: { kind: 'point', points: [p], plane: null } };
  if (kind === 'ruler' || kind === 'ellipse')
    return { state: { ...state, start: { plane, p }, draft: { kind, points: [p, p], plane: kind === 'ellipse' ? plane : null, colour } } };
  return { state };
}

function pressPolygon(
  state: ToolState,
  plane: SlicePlane,
  p: Vec3,
  colour: string,
  pixelsBetween: (a: Vec3, b: Vec3) => number | null,
): ToolOutcome {
  // A click on another plane starts again there.
  const corners = state.corners && state.corners.plane === plane ? state.corners : null;
  const first = corners?.points[0];
  const distance = first ? pixelsBetween(first, p) : null;
  if (corners && corners.points.length >= 3 && distance !== null && distance <= CLOSE_POLYGON_PX)
    return closePolygon({ ...state, corners });
  const points = corners ? [...corners.points, p] : [p];
  const draft: Draft = {
    kind: points.length >= 3 ? 'polygon' : 'ruler',
    points: points.length === 1 ? [p, p] : points,
    plane: points.length >= 3 ? plane : null,
    colour,
  };
  const status = `Polygon: ${points.length} corner${points.length === 1 ? '' : 's'}; click the first corner again or press Enter to close, Escape to drop it.`;
  return { state: { ...state, corners: { plane, points }, draft }, status };
}

/** The pointer moved with the button down: a ruler or region follows it (on the plane it started on). */
export function drag(state: ToolState, plane: SlicePlane, p: Vec3): ToolOutcome {
  const { start, draft } = state;
  if (!start || !draft || plane !== start.plane) return { state };
  const next = { ...draft, points: [start.p, p] };
  return { state: { ...state, draft: next }, status: next.kind === 'ruler' ? `Ruler: ${rulerLength(start.p, p).toFixed(1)} mm` : '' };
}

/** The button came up: a ruler or region dragged to some size is saved; a polygon goes on. */
export function release(state: ToolState, kind: MarkKind, plane: SlicePlane, p: Vec3): ToolOutcome {
  if (kind === 'polygon') return { state };
  const begun = state.start;
  const drafted = state.draft?.kind;
  const idle = { ...state, start: null, draft: null };
  if (!begun || plane !== begun.plane || (drafted !== 'ruler' && drafted !== 'ellipse')) return { state: idle };
  // A click without a drag makes nothing: a ruler or a region needs some size.
  if (rulerLength(begun.p, p) < 0.5)
    return {
      state: idle,
      status: drafted === 'ruler' ? 'Drag from one end of the ruler to the other.' : 'Drag from the centre of the region outwards.',
    };
  return { state: idle, save: { kind: drafted, points: [begun.p, p], plane: drafted === 'ellipse' ? plane : null } };
}

/** Enter (or a click on the first corner): a polygon of three corners or more is saved. */
export function closePolygon(state: ToolState): ToolOutcome {
  const done = state.corners;
  const idle = { ...state, corners: null, draft: null };
  if (!done || done.points.length < 3) return { state: idle, status: done ? 'A polygon needs at least three corners.' : '' };
  return { state: idle, save: { kind: 'polygon', points: done.points, plane: done.plane } };
}

/** Escape: the polygon being drawn is dropped. */
export function dropPolygon(state: ToolState): ToolOutcome {
  return { state: { ...state, corners: null, draft: null }, status: 'Polygon dropped.' };
}

/** A click on the 3D view's surface: a surface point when that tool is chosen. */
export function surface(state: ToolState, kind: MarkKind | '', p: Vec3): ToolOutcome {
  return kind === 'surface' ? { state, save: { kind: 'surface', points: [p], plane: null } } : { state };
}
