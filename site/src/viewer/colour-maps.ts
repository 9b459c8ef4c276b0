import { evaluate, type TransferFunction } from '../raycaster/transfer-function';
import { MAX_TF_POINTS } from '../../../contracts/view-state';

/** A colour map: stops at t from 0 to 1, linear between them. */
export interface ColourMap {
  name: string;
  stops: Array<[t: number, r: number, g: number, b: number]>;
}

// Stops sampled from the published definitions: matplotlib's bone, hot and viridis, Moreland's
// cool-warm (2009), and two medical ones: a flesh ramp for skin surfaces and a red-to-white ramp
// for contrast-filled vessels.
export const COLOUR_MAPS: ColourMap[] = [
  {
    name: 'Grey',
    stops: [
      [0, 0, 0, 0],
      [1, 1, 1, 1],
    ],
  },
  {
    name: 'Bone',
    stops: [
      [0, 0, 0, 0],
      [0.375, 0.319, 0.319, 0.444],
      [0.75, 0.652, 0.777, 0.777],
      [1, 1, 1, 1],
    ],
  },
  {
    name: 'Hot',
    stops: [
      [0, 0.0416, 0, 0],
      [0.365, 1, 0, 0],
      [0.746, 1, 1, 0],
      [1, 1, 1, 1],
    ],
  },
  {
    name: 'Cool-warm',
    stops: [
      [0, 0.23, 0.299, 0.754],
      [0.25, 0.552, 0.69, 0.996],
      [0.5, 0.865, 0.865, 0.865],
      [0.75, 0.958, 0.604, 0.482],
      [1, 0.706, 0.016, 0.15],
    ],
  },
  {
    name: 'Viridis',
    stops: [
      [0, 0.267, 0.005, 0.329],
      [0.25, 0.229, 0.322, 0.546],
      [0.5, 0.128, 0.567, 0.551],
      [0.75, 0.369, 0.789, 0.383],
      [1, 0.993, 0.906, 0.144],
    ],
  },
  {
    name: 'Flesh',
    stops: [
      [0, 0.35, 0.12, 0.08],
      [0.4, 0.78, 0.45, 0.35],
      [0.75, 0.95, 0.76, 0.64],
      [1, 1, 0.93, 0.86],
    ],
  },
  {
    name: 'Vessels',
    stops: [
      [0, 0.3, 0, 0],
      [0.5, 0.85, 0.1, 0.08],
      [0.8, 1, 0.6, 0.5],
      [1, 1, 1, 1],
    ],
  },
];

export function colourAt(map: ColourMap, t: number): [number, number, number] {
  const x = Math.min(1, Math.max(0, t));
  const i = map.stops.findIndex(([s]) => s >= x);
  if (i <= 0) return map.stops[0]!.slice(1) as [number, number, number];
  const [t0, ...c0] = map.stops[i - 1]!;
  const [t1, ...c1] = map.stops[i]!;
  const f = (x - t0) / (t1 - t0);
  return c0.map((c, k) => c + (c1[k]! - c) * f) as [number, number, number];
}

/**
 * Recolours a transfer function with a map across its working span (between its end points, or
 * across its interior when it has one, as window/level does), keeping every opacity as it was.
 * Points are added at the map's stops inside the span so the colours follow the map, not just the
 * few points there were; the total stays within what a shared view holds.
 */
export function applyColourMap(tf: TransferFunction, map: ColourMap): TransferFunction {
  if (tf.length < 2) return tf;
  const inner = tf.length > 2 ? tf.slice(1, -1) : tf;
  const lo = inner[0]!.value;
  const hi = inner[inner.length - 1]!.value;
  const width = hi - lo;
  const at = (value: number) => (width > 0 ? (value - lo) / width : 0);
  const extra = width > 0 ? map.stops.map(([t]) => lo + t * width).filter((v) => !tf.some((p) => p.value === v)) : [];
  const room = Math.max(0, MAX_TF_POINTS - tf.length);
  const values = [...tf.map((p) => p.value), ...extra.slice(0, room)].sort((a, b) => a - b);
  return values.map((value) => {
    const a = evaluate(tf, value)[3];
    const [r, g, b] = colourAt(map, at(value));
    return { value, r, g, b, a };
  });
}
