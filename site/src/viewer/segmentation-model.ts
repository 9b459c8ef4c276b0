/**
 * What the viewer shows of a segmentation, as data: which segments are shown and in what colour,
 * how opaque, filled or outlined; the colour table the GPU draws by; the segment under a point;
 * and the legend's words. Pure: the panel (segmentation-panel.ts) only carries it out.
 */
import type { Vec3 } from '../../../contracts/montage';
import type { Segment, SegmentationManifest } from '../../../contracts/segmentation';
import type { Segments3d, SegmentationView } from '../../../contracts/view-state';
import { nearestVoxel, type PatientGeometry } from '../raycaster/slice-geometry';

export type Rgb = [number, number, number];

/** How one segmentation is drawn. */
export interface LayerDisplay {
  /** Per segment (code k + 1): shown or hidden, and its colour. */
  visible: boolean[];
  colours: Rgb[];
  /** 0..1 */
  opacity: number;
  outline: boolean;
}

export const DEFAULT_OPACITY = 0.5;

/** Every segment shown in its own colour, half opaque, filled. */
export function initialDisplay(m: Pick<SegmentationManifest, 'segments'>): LayerDisplay {
  return {
    visible: m.segments.map(() => true),
    colours: m.segments.map((s) => [...s.colour] as Rgb),
    opacity: DEFAULT_OPACITY,
    outline: false,
  };
}

/** Only segment k shown (the others hidden, their colours kept). */
export function onlySegment(d: LayerDisplay, k: number): LayerDisplay {
  return { ...d, visible: d.visible.map((_, i) => i === k) };
}

/** The layer as a view state keeps it: the segments hidden and the colours changed from the segmentation's own, by value. */
export function layerView(id: string, m: Pick<SegmentationManifest, 'segments'>, d: LayerDisplay, in3d: Segments3d): SegmentationView {
  const hidden = m.segments.filter((_, k) => !d.visible[k]).map((s) => s.value);
  const colours = m.segments
    .map((s, k) => ({ value: s.value, colour: d.colours[k]!, own: s.colour }))
    .filter((c) => c.colour.some((v, i) => v !== c.own[i]))
    .map(({ value, colour }) => ({ value, colour: [...colour] as Rgb }));
  const byValue = (a: { value: number }, b: { value: number }) => a.value - b.value;
  return { id, opacity: d.opacity, outline: d.outline, in3d, hidden: hidden.sort((a, b) => a - b), colours: colours.sort(byValue) };
}

/** A view state's layer as a display of this segmentation (values it does not have are passed over). */
export function displayOfView(m: Pick<SegmentationManifest, 'segments'>, v: SegmentationView): LayerDisplay {
  const hidden = new Set(v.hidden);
  const colours = new Map(v.colours.map((c) => [c.value, c.colour]));
  return {
    visible: m.segments.map((s) => !hidden.has(s.value)),
    colours: m.segments.map((s) => [...(colours.get(s.value) ?? s.colour)] as Rgb),
    opacity: v.opacity,
    outline: v.outline,
  };
}

/** How much of the grey volume the 3D view keeps around the segments, "faint". */
export const FAINT_CONTEXT = 0.15;

/** What the 3D view draws for a choice of "Segments in the 3D view" (null: the study alone). */
export function view3dOf(choice: string, d: Pick<LayerDisplay, 'opacity'>): { opacity: number; context: number } | null {
  if (choice === 'off') return null;
  return { opacity: d.opacity, context: choice === 'only' ? 0 : FAINT_CONTEXT };
}

/** RGBA bytes per code from 0: code 0 none; code k + 1 segment k's colour, alpha 255 when shown. */
export function colourTable(d: LayerDisplay): Uint8Array {
  const out = new Uint8Array((d.colours.length + 1) * 4);
  d.colours.forEach((c, k) => {
    out.set([c[0], c[1], c[2], d.visible[k] ? 255 : 0], (k + 1) * 4);
  });
  return out;
}

/** The code at a patient point of codes on a volume's grid (0 outside it, or where no segment is). */
export function codeAt(g: PatientGeometry, codes: ArrayLike<number>, p: Vec3): number {
  const v = nearestVoxel(g, p);
  return v ? codes[v[0] + g.dims[0] * (v[1] + g.dims[1] * v[2])]! : 0;
}

/** `#rrggbb` of a colour (what a colour input holds). */
export const hexOf = (c: Rgb): string => `#${c.map((v) => v.toString(16).padStart(2, '0')).join('')}`;

/** A colour input's `#rrggbb`. */
export function rgbOf(hex: string): Rgb | null {
  const m = /^#([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(hex);
  return m ? [Number.parseInt(m[1]!, 16), Number.parseInt(m[2]!, 16), Number.parseInt(m[3]!, 16)] : null;
}

/** A volume in mL as the legend gives it: three significant figures, at most two decimals. */
export function formatMl(ml: number): string {
  if (ml === 0) return '0 mL';
  const digits = ml >= 100 ? 0 : ml >= 10 ? 1 : 2;
  return `${ml.toLocaleString('en-US', { minimumFractionDigits: digits, maximumFractionDigits: digits })} mL`;
}

/** Mean ± SD in the study's unit (nothing without voxels). */
export function formatMeanSd(s: Pick<Segment, 'mean' | 'sd'>, unit: string): string {
  if (s.mean === null || s.sd === null) return '';
  const f = (v: number) => (Math.abs(v) >= 100 ? v.toFixed(0) : Math.abs(v) >= 10 ? v.toFixed(1) : v.toFixed(2));
  return `${f(s.mean)} ± ${f(s.sd)}${unit ? ` ${unit}` : ''}`;
}

/** The readout's words for the segment at a point: its name, or nothing. */
export function segmentReadout(m: Pick<SegmentationManifest, 'segments'>, code: number): string {
  return code > 0 ? (m.segments[code - 1]?.name ?? '') : '';
}
