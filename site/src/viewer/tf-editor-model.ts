import { MAX_TF_POINTS } from '../../../contracts/view-state';
import { evaluate, type ControlPoint, type TransferFunction, type ValueDomain } from '../raycaster/transfer-function';

/**
 * The transfer-function editor's logic, pure: the widget (tf-editor.ts) only turns pointer and key
 * events into these calls and draws the result. x runs over the value domain, y over opacity
 * (0 at the bottom).
 */
export interface Size {
  width: number;
  height: number;
}

export const HIT_RADIUS = 8;
const MIN_POINTS = 2;

export function toCanvas(p: Pick<ControlPoint, 'value' | 'a'>, domain: ValueDomain, size: Size): { x: number; y: number } {
  return { x: ((p.value - domain.min) / (domain.max - domain.min)) * size.width, y: (1 - p.a) * size.height };
}

export function fromCanvas(x: number, y: number, domain: ValueDomain, size: Size): { value: number; a: number } {
  const fx = Math.min(1, Math.max(0, x / size.width));
  const fy = Math.min(1, Math.max(0, y / size.height));
  return { value: domain.min + fx * (domain.max - domain.min), a: 1 - fy };
}

/** The point under (x, y), or -1. */
export function hitTest(tf: TransferFunction, x: number, y: number, domain: ValueDomain, size: Size, radius = HIT_RADIUS): number {
  let best = -1;
  let bestDistance = radius;
  tf.forEach((p, i) => {
    const c = toCanvas(p, domain, size);
    const d = Math.hypot(c.x - x, c.y - y);
    if (d <= bestDistance) {
      best = i;
      bestDistance = d;
    }
  });
  return best;
}

/** Adds a point with the colour the TF already has there; returns the TF and the new index (-1 when full). */
export function addPoint(tf: TransferFunction, value: number, a: number): { tf: TransferFunction; index: number } {
  if (tf.length >= MAX_TF_POINTS) return { tf, index: -1 };
  const [r, g, b] = evaluate(tf, value);
  const point: ControlPoint = { value, r, g, b, a: Math.min(1, Math.max(0, a)) };
  const next = [...tf, point].sort((p, q) => p.value - q.value);
  return { tf: next, index: next.indexOf(point) };
}

/** Moves a point, keeping it between its neighbours and within the domain and 0..1 opacity. */
export function movePoint(tf: TransferFunction, index: number, value: number, a: number, domain: ValueDomain): TransferFunction {
  const lo = index > 0 ? tf[index - 1]!.value : domain.min;
  const hi = index < tf.length - 1 ? tf[index + 1]!.value : domain.max;
  return tf.map((p, i) => (i === index ? { ...p, value: Math.min(hi, Math.max(lo, value)), a: Math.min(1, Math.max(0, a)) } : p));
}

/** Removes a point; the TF keeps at least two. */
export function removePoint(tf: TransferFunction, index: number): TransferFunction {
  if (tf.length <= MIN_POINTS || index < 0 || index >= tf.length) return tf;
  return tf.filter((_, i) => i !== index);
}

/** Arrow keys: left/right move by 1 % of the domain (10 % with shift), up/down by 0.02 opacity (0.1). */
export function nudge(tf: TransferFunction, index: number, key: string, shift: boolean, domain: ValueDomain): TransferFunction | null {
  const p = tf[index];
  if (!p) return null;
  const dv = (domain.max - domain.min) * (shift ? 0.1 : 0.01);
  const da = shift ? 0.1 : 0.02;
  const moves: Record<string, [number, number]> = { ArrowLeft: [-dv, 0], ArrowRight: [dv, 0], ArrowUp: [0, da], ArrowDown: [0, -da] };
  const move = moves[key];
  return move ? movePoint(tf, index, p.value + move[0], p.a + move[1], domain) : null;
}

/** Sets a point's colour from a #rrggbb string. */
export function recolour(tf: TransferFunction, index: number, hex: string): TransferFunction {
  const m = /^#([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(hex);
  if (!m) return tf;
  const [r, g, b] = [m[1]!, m[2]!, m[3]!].map((h) => parseInt(h, 16) / 255) as [number, number, number];
  return tf.map((p, i) => (i === index ? { ...p, r, g, b } : p));
}

export function hexOf(p: ControlPoint): string {
  return `#${[p.r, p.g, p.b]
    .map((c) =>
      Math.round(c * 255)
        .toString(16)
        .padStart(2, '0'),
    )
    .join('')}`;
}

/** A short description of a point for assistive technology. */
export function describePoint(p: ControlPoint, unit: string, index: number, count: number): string {
  return `point ${index + 1} of ${count}: value ${p.value.toFixed(1)}${unit ? ` ${unit}` : ''}, opacity ${(p.a * 100).toFixed(0)} %`;
}

/**
 * Window/level on a transfer function, as on slices: the points scale about their centre by
 * `widen` and shift by `level` (physical units). With interior points, the two end points stay
 * where they are (they usually sit at the ends of the range) and the interior stays between them.
 * Always applied to the function as it was when the gesture began, so a drag back undoes it.
 */
export function windowLevel(base: TransferFunction, level: number, widen: number): TransferFunction {
  if (base.length < 2) return base;
  const pinned = base.length > 2;
  const moving = pinned ? base.slice(1, -1) : base;
  const centre = (moving[0]!.value + moving[moving.length - 1]!.value) / 2;
  const lo = pinned ? base[0]!.value : -Infinity;
  const hi = pinned ? base[base.length - 1]!.value : Infinity;
  return base.map((p, i) => {
    if (pinned && (i === 0 || i === base.length - 1)) return p;
    return { ...p, value: Math.min(hi, Math.max(lo, centre + (p.value - centre) * widen + level)) };
  });
}

/** Window/level from a right-drag in CSS pixels: right widens, left narrows; down raises the level. */
export function dragWindowLevel(base: TransferFunction, dx: number, dy: number, domain: ValueDomain): TransferFunction {
  return windowLevel(base, (dy * (domain.max - domain.min)) / 500, Math.exp(dx / 200));
}

/**
 * Window/level on the grey window of MIP, MinIP and average (normalised values shown black and
 * white), from a right-drag: right widens, down raises the level. Stays inside 0..1, never empty.
 */
export function dragWindow(base: readonly [number, number], dx: number, dy: number): [number, number] {
  if (dx === 0 && dy === 0) return [base[0], base[1]];
  const width = Math.min(1, Math.max(1e-3, (base[1] - base[0]) * Math.exp(dx / 200)));
  const centre = Math.min(1 - width / 2, Math.max(width / 2, (base[0] + base[1]) / 2 + dy / 500));
  return [centre - width / 2, centre + width / 2];
}

/** Round values (1, 2 or 5 × 10^n apart) for an axis from `min` to `max`, about `count` of them. */
export function niceTicks(min: number, max: number, count = 5): number[] {
  if (!(max > min)) return [min];
  const raw = (max - min) / count;
  const power = 10 ** Math.floor(Math.log10(raw));
  // The round step nearest the raw one (by ratio).
  const step = [1, 2, 5, 10]
    .map((m) => m * power)
    .reduce((best, s) => (Math.abs(Math.log(s / raw)) < Math.abs(Math.log(best / raw)) ? s : best));
  const ticks: number[] = [];
  for (let v = Math.ceil(min / step) * step; v <= max + step * 1e-9; v += step)
    ticks.push(Math.abs(v) < step * 1e-9 ? 0 : Number(v.toPrecision(12)));
  return ticks;
}

/** A point's value and opacity typed in: moved within its neighbours, opacity in per cent. */
export function setPointNumbers(
  tf: TransferFunction,
  index: number,
  value: number,
  opacityPercent: number,
  domain: ValueDomain,
): TransferFunction {
  if (!Number.isFinite(value) || !Number.isFinite(opacityPercent)) return tf;
  return movePoint(tf, index, value, opacityPercent / 100, domain);
}
