// The render benchmark's page: Tessera and NiiVue on the same volume, the same canvas size, timed
// the same way (a frame, then a 1-pixel readPixels so the GPU has finished). window.tesseraBench.
import { Niivue } from '@niivue/niivue';
import { standardView, type Projection, type StandardView } from '../raycaster/camera';
import { loadMontagePages } from '../raycaster/loader';
import type { MontageManifest } from '../../../contracts/montage';
import { DEFAULT_PARAMS, type Mode } from '../raycaster/render-params';
import { createRenderer, type Renderer } from '../raycaster/renderer';
import { sampleTable, TABLE_SIZE, type TransferFunction } from '../raycaster/transfer-function';
import { FITTED, sliceFrame, volumeCentre, type SlicePlane } from '../raycaster/slice-geometry';
import type { Rect } from '../raycaster/slice-plan';
import type { Vec3 } from '../../../contracts/montage';
import { initialWindow } from '../viewer/slice-windows';

export interface BenchOptions {
  width: number;
  height: number;
  frames: number;
  mode: Mode;
  view: StandardView;
  projection: Projection;
  /** Also time a slice view of this plane (through `position`, RAS mm; the volume's centre by default). */
  mpr?: SlicePlane;
  position?: Vec3;
  /** Also time the 2×2 workspace: the 3D view and three slice views in the quarters of the canvas. */
  layout?: '2x2';
}

/** Slice-view timings, in the same run as the 3D frames they are compared with. */
export interface SliceTiming {
  plane?: SlicePlane;
  position?: Vec3;
  /** Median redraw of one slice view filling the canvas. */
  medianSliceMs?: number;
  /** That over the median full-quality 3D frame of the same volume and canvas (target below 0.1). */
  sliceToFrame?: number;
  /** The 2×2 layout: every view redrawn at full quality, and a crosshair drag (three full slices, the 3D view at its reduced quality). */
  medianLayoutMs?: number;
  medianDragLayoutMs?: number;
  dragSlicesFullResolution?: boolean;
}

export interface Timing {
  medianFrameMs: number;
  minFrameMs: number;
  firstFrameMs: number;
  samplesPerVoxel: number;
  canvas: string;
  gpuBytes?: number;
  /** Share of the final frame's pixels that are not black: both renderers should show a similar picture. */
  coverage?: number;
}

/** The share of non-black pixels of what is on the canvas now. */
function coverage(gl: WebGL2RenderingContext): number {
  const w = gl.drawingBufferWidth;
  const h = gl.drawingBufferHeight;
  const data = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, data);
  let n = 0;
  for (let i = 0; i < data.length; i += 4) if (data[i]! + data[i + 1]! + data[i + 2]! > 15) n++;
  return n / (w * h);
}

const pixel = new Uint8Array(4);

function canvasOf(id: string, o: BenchOptions): HTMLCanvasElement {
  const canvas = document.getElementById(id) as HTMLCanvasElement;
  canvas.style.width = `${o.width}px`;
  canvas.style.height = `${o.height}px`;
  canvas.width = o.width;
  canvas.height = o.height;
  return canvas;
}

/** One frame: a draw, then a 1-pixel readPixels so the GPU has finished; its time in ms. */
function timeFrame(gl: WebGL2RenderingContext, draw: () => void): number {
  const t = performance.now();
  draw();
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  return performance.now() - t;
}

function summary(times: number[]): { medianFrameMs: number; minFrameMs: number } {
  const sorted = [...times].sort((a, b) => a - b);
  return { medianFrameMs: sorted[Math.floor(sorted.length / 2)]!, minFrameMs: sorted[0]! };
}

/** An opacity ramp over the upper part of the volume's physical range, with lighting. */
function benchTransferFunction(manifest: MontageManifest): TransferFunction {
  const lo = manifest.value.intercept;
  const hi = manifest.value.intercept + manifest.value.slope * (manifest.encoding.kind === 'gray16' ? 65535 : 255);
  const { min, max } = manifest.histogram;
  const a = min + (max - min) * 0.25;
  const b = min + (max - min) * 0.75;
  return [
    { value: lo, r: 0, g: 0, b: 0, a: 0 },
    { value: a, r: 0.8, g: 0.5, b: 0.35, a: 0 },
    { value: b, r: 1, g: 0.9, b: 0.8, a: 0.5 },
    { value: hi, r: 1, g: 1, b: 1, a: 0.8 },
  ];
}

/** NiiVue's render azimuth and elevation (degrees) for each standard view. */
const NIIVUE_VIEWS: Record<StandardView, [number, number]> = {
  anterior: [180, 0],
  posterior: [0, 0],
  left: [90, 0],
  right: [270, 0],
  superior: [180, 90],
  inferior: [180, -90],
};

interface Subject {
  gl: WebGL2RenderingContext;
  draw: () => void;
  firstFrameMs: number;
}

/** Tessera on the montage at `base`, first frame drawn. */
async function openTessera(base: string, o: BenchOptions): Promise<Subject & { renderer: Renderer; manifest: MontageManifest; canvas: HTMLCanvasElement }> {
  const started = performance.now();
  const manifest = (await (await fetch(`${base}/manifest.json`)).json()) as MontageManifest;
  const pages = await loadMontagePages(manifest, (file) => `${base}/${file}`);
  const canvas = canvasOf('bench-tessera', o);
  const renderer = createRenderer(canvas);
  renderer.setMontage(manifest, pages);
  renderer.setTransferFunction(benchTransferFunction(manifest));
  const codeMax = manifest.encoding.kind === 'gray16' ? 65535 : 255;
  const grey: [number, number] = [(manifest.histogram.min - manifest.value.intercept) / manifest.value.slope / codeMax, (manifest.histogram.max - manifest.value.intercept) / manifest.value.slope / codeMax];
  // Early termination at 0.95 as NiiVue's shader does, so both stop rays at the same opacity.
  renderer.setParams({ ...DEFAULT_PARAMS, earlyTermination: 0.95, mode: o.mode, stepVoxels: 1, emptySpaceSkipping: true, window: grey });
  renderer.setCamera(standardView(o.view, o.projection));
  const gl = renderer.gl;
  renderer.render();
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  return { gl, draw: () => renderer.render(), firstFrameMs: performance.now() - started, renderer, manifest, canvas };
}

/** NiiVue on the NIfTI at `url` (the same codes), with Tessera's TF and view, zoomed to cover `matchCoverage`. */
async function openNiivue(url: string, o: BenchOptions, manifest: MontageManifest, matchCoverage: number): Promise<Subject> {
  const started = performance.now();
  const canvas = canvasOf('bench-niivue', o);
  const nv = new Niivue({ isResizeCanvas: false, show3Dcrosshair: false, backColor: [0, 0, 0, 1] });
  await nv.attachToCanvas(canvas);
  // The same transfer function as Tessera's, as a NiiVue colour map over the stored codes (the
  // NIfTI holds the montage's codes), so both integrate the same colours and opacities. The map
  // spans the data's own range, the TF sampled at each of its 256 entries: NiiVue clamps a
  // calibration range wider than the data to the data, which would stretch a map over the
  // whole code range (a 16-bit volume's air then turned opaque and NiiVue drew a solid box).
  const code = (v: number) => (v - manifest.value.intercept) / manifest.value.slope;
  const { min, max } = manifest.histogram;
  const table = sampleTable(benchTransferFunction(manifest), { min, max });
  const byte = (x: number) => Math.round(Math.min(1, Math.max(0, x)) * 255);
  const channel = (c: number) => Array.from({ length: TABLE_SIZE }, (_, i) => byte(table[4 * i + c]!));
  nv.addColormap('tessera-bench', { R: channel(0), G: channel(1), B: channel(2), A: channel(3), I: Array.from({ length: TABLE_SIZE }, (_, i) => i) });
  await nv.loadVolumes([{ url, colormap: 'tessera-bench', cal_min: code(min), cal_max: code(max) }]);
  nv.setSliceType(nv.sliceTypeRender);
  // The same side of the volume (NiiVue's render is always orthographic).
  nv.setRenderAzimuthElevation(...NIIVUE_VIEWS[o.view]);
  await nv.setVolumeRenderIllumination(0.6);
  const gl = nv.gl as WebGL2RenderingContext;
  nv.drawScene();
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  const firstFrameMs = performance.now() - started;
  // The two fit the volume to the canvas differently: zoom NiiVue until the picture covers the
  // same share of the canvas as Tessera's, so both cast rays through the same number of pixels.
  for (let i = 0; i < 3 && matchCoverage > 0; i++) {
    const now = coverage(gl);
    if (now <= 0 || Math.abs(now / matchCoverage - 1) < 0.03) break;
    nv.setScale(nv.volScaleMultiplier * Math.sqrt(matchCoverage / now));
    nv.drawScene();
  }
  return { gl, draw: () => nv.drawScene(), firstFrameMs };
}

const bench = {
  /**
   * Tessera (with and without empty-space skipping) and NiiVue on one volume, their frames
   * interleaved (Tessera, Tessera unskipped, NiiVue, and again), so a machine that slows down
   * for a while slows all three alike and the ratio stays meaningful.
   */
  async compare(base: string, niftiUrl: string, o: BenchOptions): Promise<{ tessera: Timing; tesseraNoSkipping: Timing; niivue: Timing; screenshot: string; slices: SliceTiming | null }> {
    const tessera = await openTessera(base, o);
    const tesseraCoverage = coverage(tessera.gl);
    const niivue = await openNiivue(niftiUrl, o, tessera.manifest, tesseraCoverage);
    const niivueCoverage = coverage(niivue.gl);
    const { renderer } = tessera;
    const skipping = (on: boolean) => () => {
      renderer.setParams({ emptySpaceSkipping: on });
      renderer.render();
    };
    skipping(false)();
    const times = { skip: [] as number[], plain: [] as number[], niivue: [] as number[] };
    // Each timed frame follows an untimed one of the same renderer, so its caches are as warm as
    // they would be on a page that shows only that renderer.
    const warmFrame = (gl: WebGL2RenderingContext, draw: () => void) => (timeFrame(gl, draw), timeFrame(gl, draw));
    for (let i = 0; i < o.frames; i++) {
      times.skip.push(warmFrame(tessera.gl, skipping(true)));
      times.plain.push(warmFrame(tessera.gl, skipping(false)));
      times.niivue.push(warmFrame(niivue.gl, niivue.draw));
    }
    renderer.setParams({ emptySpaceSkipping: true });
    renderer.render();
    let screenshot = tessera.canvas.toDataURL('image/png');
    const slices = timeSlices(renderer, tessera.manifest, o, summary(times.skip).medianFrameMs);
    if (slices.screenshot) screenshot = slices.screenshot;
    const gpuBytes = renderer.gpuBytes();
    renderer.dispose();
    const common = { samplesPerVoxel: 1, canvas: `${o.width}x${o.height}` };
    return {
      tessera: { ...summary(times.skip), firstFrameMs: tessera.firstFrameMs, ...common, gpuBytes, coverage: tesseraCoverage },
      tesseraNoSkipping: { ...summary(times.plain), firstFrameMs: tessera.firstFrameMs, ...common },
      // NiiVue's ray step is fixed by its shader: one sample per voxel crossed.
      niivue: { ...summary(times.niivue), firstFrameMs: niivue.firstFrameMs, ...common, coverage: niivueCoverage },
      screenshot,
      slices: slices.timing,
    };
  },
};

/**
 * The slice views on the benchmark's renderer (the same texture): one view filling the canvas at
 * square millimetre pixels, and the 2×2 layout redrawn whole and as during a crosshair drag.
 */
function timeSlices(renderer: Renderer, manifest: MontageManifest, o: BenchOptions, frameMs: number): { timing: SliceTiming | null; screenshot?: string } {
  if (!o.mpr && !o.layout) return { timing: null };
  const volume = renderer.volume!;
  const gl = renderer.gl;
  const window = initialWindow(manifest);
  const crosshair = o.position ?? volumeCentre(volume);
  const slice = (plane: SlicePlane, rect: Rect) => renderer.renderSlice({ frame: sliceFrame(volume, plane, crosshair, FITTED, rect.width, rect.height), window, nearest: false }, rect);
  const median = (draw: () => void) => {
    const times: number[] = [];
    for (let i = 0; i < Math.max(5, 2 * o.frames); i++) {
      timeFrame(gl, draw);
      times.push(timeFrame(gl, draw));
    }
    return summary(times).medianFrameMs;
  };
  const timing: SliceTiming = {};
  let screenshot: string | undefined;
  const whole = { x: 0, y: 0, width: o.width, height: o.height };
  if (o.mpr) {
    const plane = o.mpr;
    timing.plane = plane;
    timing.position = crosshair;
    timing.medianSliceMs = median(() => slice(plane, whole));
    timing.sliceToFrame = timing.medianSliceMs / frameMs;
    slice(plane, whole);
    screenshot = (gl.canvas as HTMLCanvasElement).toDataURL('image/png');
  }
  if (o.layout) {
    const w = Math.floor(o.width / 2);
    const h = Math.floor(o.height / 2);
    const quarter = (i: number): Rect => ({ x: (i % 2) * w, y: (1 - Math.floor(i / 2)) * h, width: w, height: h });
    const planes: SlicePlane[] = ['axial', 'coronal', 'sagittal'];
    const layout = (scale: number) => () => {
      renderer.render({ scale, rect: quarter(0) });
      planes.forEach((plane, i) => slice(plane, quarter(i + 1)));
    };
    timing.medianLayoutMs = median(layout(1));
    timing.medianDragLayoutMs = median(layout(0.5));
    // During a drag the slices are drawn at full resolution (only the 3D view is reduced).
    timing.dragSlicesFullResolution = true;
    if (!o.mpr) {
      layout(1)();
      screenshot = (gl.canvas as HTMLCanvasElement).toDataURL('image/png');
    }
  }
  return screenshot ? { timing, screenshot } : { timing };
}

declare global {
  interface Window {
    tesseraBench: typeof bench;
  }
}
window.tesseraBench = bench;
document.body.dataset['benchReady'] = 'true';
