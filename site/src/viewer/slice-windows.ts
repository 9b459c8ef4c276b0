/**
 * Standard windows for the slice views, as width and level in HU (the values radiologists use;
 * source: Radiopaedia, "Windowing (CT)", and the same numbers in 3D Slicer's and OHIF's CT
 * presets). `lo`/`hi` are the values drawn black and white: level ∓ width / 2.
 */
export interface SliceWindow {
  name: string;
  width: number;
  level: number;
}

export const CT_WINDOWS: readonly SliceWindow[] = [
  { name: 'Brain', width: 80, level: 40 },
  { name: 'Subdural', width: 215, level: 75 },
  { name: 'Stroke', width: 40, level: 40 },
  { name: 'Bone', width: 1800, level: 400 },
  { name: 'Lung', width: 1500, level: -600 },
  { name: 'Abdomen', width: 400, level: 50 },
  { name: 'Liver', width: 150, level: 30 },
  { name: 'Mediastinum', width: 350, level: 50 },
];

/** A window as the values drawn black and white. */
export function windowRange(w: Pick<SliceWindow, 'width' | 'level'>): [number, number] {
  return [w.level - w.width / 2, w.level + w.width / 2];
}

/** Width and level of a [lo, hi] window. */
export function widthLevel(range: readonly [number, number]): { width: number; level: number } {
  return { width: range[1] - range[0], level: (range[0] + range[1]) / 2 };
}

/**
 * The automatic window (MR, or any study without HU): the 1st to 99.5th percentile of the
 * histogram, leaving the air that fills most bins out of the lower end when it is the mode.
 */
export function automaticWindow(histogram: { min: number; max: number; counts: readonly number[] }): [number, number] {
  const { min, max, counts } = histogram;
  const n = counts.length;
  if (n === 0 || !(max > min)) return [min, max > min ? max : min + 1];
  const binWidth = (max - min) / n;
  // The background (the first bins up to the first local minimum after the lowest one) is left out.
  let start = 0;
  while (start + 1 < n && counts[start + 1]! <= counts[start]! && start < n / 4) start++;
  const total = counts.slice(start).reduce((a, b) => a + b, 0);
  if (total === 0) return [min, max];
  const at = (share: number) => {
    let sum = 0;
    for (let i = start; i < n; i++) {
      sum += counts[i]!;
      if (sum >= share * total) return min + (i + 1) * binWidth;
    }
    return max;
  };
  const lo = start > 0 ? min + start * binWidth : at(0.01);
  const hi = Math.max(at(0.995), lo + binWidth);
  return [lo, hi];
}

/** The window a study opens with in its slice views: Abdomen-like soft tissue for CT in HU, else automatic. */
export function initialWindow(manifest: {
  modality: string;
  value: { unit: string };
  histogram: { min: number; max: number; counts: readonly number[] };
}): [number, number] {
  if (manifest.modality === 'CT' && manifest.value.unit === 'HU') return windowRange(CT_WINDOWS.find((w) => w.name === 'Abdomen')!);
  return automaticWindow(manifest.histogram);
}

/**
 * Right-drag on a slice view: right widens, up raises the level (as in most viewers), by a
 * share of the study's value range per pixel.
 */
export function dragSliceWindow(start: readonly [number, number], dx: number, dy: number, range: number): [number, number] {
  const { width, level } = widthLevel(start);
  const perPixel = range / 500;
  const nextWidth = Math.max(range / 1000, width + dx * perPixel);
  const nextLevel = level - dy * perPixel;
  return [nextLevel - nextWidth / 2, nextLevel + nextWidth / 2];
}
