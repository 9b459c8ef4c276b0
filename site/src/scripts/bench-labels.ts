/**
 * The benchmark's segmentation figures: the montage's first segmentation (labels/1/) put on the
 * renderer's label layer, then the 3D frame and a slice view timed with the segments shown and
 * without, interleaved in the same page, and the label layer's graphics memory.
 */
import type { SegmentationManifest } from '../../../contracts/segmentation';
import { fromUrls } from '../raycaster/dom/loader';
import type { Renderer } from '../raycaster/renderer';
import { FITTED, sliceFrame, volumeCentre } from '../raycaster/slice-geometry';
import { loadLabels } from '../viewer/segmentation-load';
import { colourTable, DEFAULT_OPACITY, FAINT_CONTEXT, initialDisplay } from '../viewer/segmentation-model';
import type { BenchOptions } from './bench-common';

export interface LabelTiming {
  segments: number;
  /** Median full-quality 3D frame with the segments drawn (the study faint around them; the segments alone), and without. */
  frameMs: number;
  frameOnlyMs: number;
  frameWithoutMs: number;
  /** Median slice view (the `mpr` plane, else axial) filling the canvas, with the overlay and without. */
  sliceMs: number;
  sliceWithoutMs: number;
  /** Graphics memory the segmentation adds: its label texture and colour table. */
  gpuBytes: number;
}

/** The montage's first segmentation on the renderer's layer, or null when it has none. */
export async function loadBenchLabels(renderer: Renderer, base: string): Promise<SegmentationManifest | null> {
  const answer = await fetch(`${base}/labels/1/manifest.json`);
  if (!answer.ok) return null;
  const manifest = (await answer.json()) as SegmentationManifest;
  const data = await loadLabels(
    manifest,
    fromUrls((file) => `${base}/labels/1/${file}`),
    renderer.volume!.dims,
  );
  renderer.labels.set(data);
  renderer.labels.setColours(colourTable(initialDisplay(manifest)));
  return manifest;
}

/** Frames and slices with the segmentation and without, interleaved (`time` draws once and returns its milliseconds). */
export function timeLabels(
  renderer: Renderer,
  manifest: SegmentationManifest,
  o: BenchOptions,
  window: [number, number],
  time: (draw: () => void) => number,
): LabelTiming {
  const layer = renderer.labels;
  const volume = renderer.volume!;
  const whole = { x: 0, y: 0, width: o.width, height: o.height };
  const frame = sliceFrame(volume, o.mpr ?? 'axial', o.position ?? volumeCentre(volume), FITTED, o.width, o.height);
  const overlay = { opacity: DEFAULT_OPACITY, outline: false, sixteen: manifest.encoding.kind === 'label16' };
  const shown = { opacity: DEFAULT_OPACITY, context: FAINT_CONTEXT };
  const times = {
    frame: [] as number[],
    only: [] as number[],
    frameWithout: [] as number[],
    slice: [] as number[],
    sliceWithout: [] as number[],
  };
  for (let i = 0; i < Math.max(5, o.frames); i++) {
    layer.view3d = shown;
    times.frame.push(time(() => renderer.render()));
    layer.view3d = { ...shown, context: 0 };
    times.only.push(time(() => renderer.render()));
    layer.view3d = null;
    times.frameWithout.push(time(() => renderer.render()));
    times.slice.push(time(() => renderer.renderSlice({ frame, window, nearest: false, labels: overlay }, whole)));
    times.sliceWithout.push(time(() => renderer.renderSlice({ frame, window, nearest: false }, whole)));
  }
  const median = (list: number[]) => [...list].sort((a, b) => a - b)[Math.floor(list.length / 2)]!;
  layer.view3d = shown;
  renderer.render();
  return {
    segments: manifest.segments.length,
    frameMs: median(times.frame),
    frameOnlyMs: median(times.only),
    frameWithoutMs: median(times.frameWithout),
    sliceMs: median(times.slice),
    sliceWithoutMs: median(times.sliceWithout),
    gpuBytes: layer.bytes(),
  };
}
