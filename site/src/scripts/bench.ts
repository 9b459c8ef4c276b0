// The render benchmark's page: Tessera, NiiVue and vtk.js on the same volume, the same canvas size
// and the same fitted framing, timed the same way (a frame, then a 1-pixel readPixels so the GPU has
// finished). window.tesseraBench.
import { Niivue } from '@niivue/niivue';
import { standardView, type StandardView } from '../raycaster/camera';
import type { MontageManifest } from '../../../contracts/montage';
import { DEFAULT_PARAMS } from '../raycaster/render-params';
import { createRenderer, type Renderer } from '../raycaster/renderer';
import { fromUrls } from '../raycaster/dom/loader';
import { loadProgressively } from '../raycaster/dom/progressive';
import { fitOccupied } from '../raycaster/fit';
import type { GpuLimits } from '../raycaster/limits';
import { sampleTable, TABLE_SIZE, type TransferFunction } from '../raycaster/transfer-function';
import { FITTED, sliceFrame, STANDARD_PLANES, turnPlanes, volumeCentre, type SlicePlane } from '../raycaster/slice-geometry';
import type { Rect } from '../raycaster/slice-plan';
import type { Vec3 } from '../../../contracts/montage';
import { initialWindow } from '../viewer/slice-windows';
import { openVtk } from './bench-vtk';
import type { ThickSlice } from '../raycaster/thick-slice';
import { loadBenchLabels, timeLabels, type LabelTiming } from './bench-labels';
import { checkDrawn, coverage, matchCoverage, type BenchOptions, type Peer, type Subject } from './bench-common';

export type { BenchOptions, Peer } from './bench-common';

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
  /** The same view as a thick slice: its median redraw, and that over the one-voxel slice and over the 3D frame. */
  thick?: { mm: number; mode: string; medianMs: number; toSlice: number; toFrame: number };
  /** With the planes turned (oblique): the turn, and the standard plane's median redraw beside the oblique one's (medianSliceMs). */
  rotate?: { axis: Vec3; degrees: number; standardSliceMs: number };
}

export interface Timing {
  medianFrameMs: number;
  minFrameMs: number;
  /**
   * From the manifest's request (a peer: the volume's) to the first full-resolution frame; the
   * graphics context is made before it (contextMs), as the viewer makes it before any download.
   */
  firstFrameMs: number;
  /** Making the renderer's graphics context, before the first frame's timing starts. */
  contextMs?: number;
  samplesPerVoxel: number;
  canvas: string;
  gpuBytes?: number;
  /** Share of the final frame's pixels that are not black: every renderer should show a similar picture. */
  coverage?: number;
}

/** Tessera's own figures beside the common ones. */
export interface TesseraTiming extends Timing {
  /** Whether the volume is held at reduced resolution (it did not fit the device). */
  downsampled: boolean;
  /** From the manifest's request to the first frame of the coarse level (null: the manifest has none). */
  coarseFrameMs: number | null;
  /** How the volume sits on the GPU: slabs and where the lighting gradients come from. */
  slabs: number;
  gradients: 'texture' | 'shader';
  dims: Vec3;
  /**
   * Where the full resolution's load went (ms): its stream's wall time from its first request to
   * its last page on the GPU (fetching, decoding in the page workers and uploading overlap), the
   * decoding summed over the workers, the upload and the brick ranges on this thread, and the
   * first full frame after it.
   */
  breakdown: { streamMs: number; decodeMs: number; uploadMs: number; rangesMs: number; finishMs: number; firstFrameMs: number };
  /** Chromium's resident memory at its highest while this volume loaded and rendered, above the same browser with the page open and idle (large volumes, measured by the bench script). */
  peakMemoryBytes?: number;
  /** At that peak, each kind of Chromium process's part of it (gpu-process, renderer, …), above its own at rest. */
  peakMemoryParts?: Record<string, number>;
}

export interface CompareResult {
  tessera: TesseraTiming;
  tesseraNoSkipping: Timing;
  /** With lighting, when the gradients were precomputed: the same frames with gradients from the shader (the memory-free choice's price). */
  tesseraShaderGradients?: Timing;
  niivue?: Timing;
  vtk?: Timing;
  screenshot: string;
  slices: SliceTiming | null;
  /** With a segmentation (and `labels`), the same frames and a slice with it and without. */
  labels?: LabelTiming;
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

/** An opacity ramp over the upper part of the volume's physical range. */
export function benchTransferFunction(manifest: MontageManifest): TransferFunction {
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

/**
 * Tessera on the montage at `base` as the viewer loads it: the coarse level first (timed to its
 * first frame), then the full resolution, framed by the workspace's fit (on the first level
 * shown, kept after, as the viewer does).
 */
async function openTessera(
  base: string,
  o: BenchOptions,
  gradients: GpuLimits['gradients'] = 'auto',
): Promise<
  Subject & { renderer: Renderer; manifest: MontageManifest; canvas: HTMLCanvasElement; coarseFrameMs: number | null } & Pick<
      TesseraTiming,
      'breakdown'
    >
> {
  // The graphics context first, as the viewer makes it before any download (viewer.ts): the
  // first frame is timed from the manifest's request, and the context's making beside it.
  const canvas = canvasOf('bench-tessera', o);
  const making = performance.now();
  const renderer = createRenderer(canvas);
  const started = performance.now();
  const contextMs = started - making;
  const manifest = (await (await fetch(`${base}/manifest.json`)).json()) as MontageManifest;
  renderer.setTransferFunction(benchTransferFunction(manifest));
  const codeMax = manifest.encoding.kind === 'gray16' ? 65535 : 255;
  const grey: [number, number] = [
    (manifest.histogram.min - manifest.value.intercept) / manifest.value.slope / codeMax,
    (manifest.histogram.max - manifest.value.intercept) / manifest.value.slope / codeMax,
  ];
  // Early termination at 0.95 as NiiVue's shader does, so both stop rays at the same opacity.
  renderer.setParams({
    ...DEFAULT_PARAMS,
    earlyTermination: 0.95,
    mode: o.mode,
    stepVoxels: 1,
    emptySpaceSkipping: true,
    window: grey,
    lighting: { ...DEFAULT_PARAMS.lighting, enabled: o.lighting },
  });
  renderer.setCamera(standardView(o.view, o.projection));
  const gl = renderer.gl;
  let coarseFrameMs: number | null = null;
  let framed = false;
  let frameMs = 0;
  const timings = await loadProgressively(
    renderer,
    manifest,
    fromUrls((file) => `${base}/${file}`),
    {
      onLevel: (level) => {
        if (!framed) renderer.setCamera(fitOccupied(renderer, o.width, o.height)!);
        framed = true;
        const drawn = performance.now();
        renderer.render();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
        frameMs = performance.now() - drawn;
        if (level === 'coarse') coarseFrameMs = performance.now() - started;
      },
    },
    { gradients },
  );
  const { streamMs, decodeMs, uploadMs, rangesMs, finishMs } = timings.full;
  const breakdown = { streamMs, decodeMs, uploadMs, rangesMs, finishMs, firstFrameMs: frameMs };
  return {
    gl,
    draw: () => renderer.render(),
    firstFrameMs: performance.now() - started,
    contextMs,
    renderer,
    manifest,
    canvas,
    coarseFrameMs,
    breakdown,
  };
}

/** NiiVue on the NIfTI at `url` (the same codes), with Tessera's TF and view, zoomed to cover `target`. */
async function openNiivue(url: string, o: BenchOptions, manifest: MontageManifest, target: number): Promise<Subject> {
  const canvas = canvasOf('bench-niivue', o);
  const making = performance.now();
  const nv = new Niivue({ isResizeCanvas: false, show3Dcrosshair: false, backColor: [0, 0, 0, 1] });
  await nv.attachToCanvas(canvas);
  const started = performance.now();
  const contextMs = started - making;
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
  nv.addColormap('tessera-bench', {
    R: channel(0),
    G: channel(1),
    B: channel(2),
    A: channel(3),
    I: Array.from({ length: TABLE_SIZE }, (_, i) => i),
  });
  await nv.loadVolumes([{ url, colormap: 'tessera-bench', cal_min: code(min), cal_max: code(max) }]);
  nv.setSliceType(nv.sliceTypeRender);
  // The same side of the volume (NiiVue's render is always orthographic).
  nv.setRenderAzimuthElevation(...NIIVUE_VIEWS[o.view]);
  await nv.setVolumeRenderIllumination(o.lighting ? 0.6 : 0);
  const gl = nv.gl as WebGL2RenderingContext;
  nv.drawScene();
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  const firstFrameMs = performance.now() - started;
  checkDrawn('NiiVue', gl);
  matchCoverage(gl, target, (f) => {
    nv.setScale(nv.volScaleMultiplier * f);
    nv.drawScene();
  });
  return { gl, draw: () => nv.drawScene(), firstFrameMs, contextMs };
}

/** A peer opened on the same volume, view and coverage as Tessera's. */
function openPeer(peer: Peer, niftiUrl: string, o: BenchOptions, manifest: MontageManifest, target: number): Promise<Subject> {
  return peer === 'niivue'
    ? openNiivue(niftiUrl, o, manifest, target)
    : openVtk(niftiUrl, o, manifest, target, benchTransferFunction(manifest));
}

/** Each timed frame follows an untimed one of the same renderer, so its caches are as warm as on a page that shows only that renderer. */
const warmFrame = (gl: WebGL2RenderingContext, draw: () => void) => (timeFrame(gl, draw), timeFrame(gl, draw));
const common = (o: BenchOptions) => ({ samplesPerVoxel: 1, canvas: `${o.width}x${o.height}` });
/** A renderer's timing: its frames, and the first frame and context of what drew them (with the share it covered, where asked). */
const timing = (times: number[], drawn: Pick<Subject, 'firstFrameMs' | 'contextMs'>, o: BenchOptions, covered?: number): Timing => ({
  ...summary(times),
  firstFrameMs: drawn.firstFrameMs,
  contextMs: drawn.contextMs,
  ...common(o),
  ...(covered === undefined ? {} : { coverage: covered }),
});

function tesseraTiming(t: Awaited<ReturnType<typeof openTessera>>, times: number[], o: BenchOptions, cover: number): TesseraTiming {
  const plan = t.renderer.plan!;
  return {
    ...summary(times),
    firstFrameMs: t.firstFrameMs,
    contextMs: t.contextMs,
    coarseFrameMs: t.coarseFrameMs,
    breakdown: t.breakdown,
    ...common(o),
    gpuBytes: t.renderer.gpuBytes(),
    coverage: cover,
    downsampled: plan.factor > 1,
    slabs: plan.slabs.length,
    gradients: plan.gradients,
    dims: t.renderer.volume!.dims,
  };
}

const bench = {
  /**
   * Tessera (with and without empty-space skipping, and with lighting from shader gradients where
   * it precomputes them) and the peers on one volume in one page, their frames interleaved, so a
   * machine that slows down for a while slows all alike and the ratios stay meaningful.
   */
  async compare(base: string, niftiUrl: string, o: BenchOptions): Promise<CompareResult> {
    const tessera = await openTessera(base, o);
    const { renderer } = tessera;
    const tesseraCoverage = coverage(tessera.gl);
    const peers = new Map<Peer, Subject & { coverage: number }>();
    for (const peer of o.peers) {
      const subject = await openPeer(peer, niftiUrl, o, tessera.manifest, tesseraCoverage);
      peers.set(peer, { ...subject, coverage: coverage(subject.gl) });
    }
    const skipping = (on: boolean) => () => {
      renderer.setParams({ emptySpaceSkipping: on });
      renderer.render();
    };
    const times = { skip: [] as number[], plain: [] as number[], peers: new Map<Peer, number[]>(o.peers.map((p) => [p, []])) };
    for (let i = 0; i < o.frames; i++) {
      times.skip.push(warmFrame(tessera.gl, skipping(true)));
      times.plain.push(warmFrame(tessera.gl, skipping(false)));
      for (const [peer, subject] of peers) times.peers.get(peer)!.push(warmFrame(subject.gl, subject.draw));
    }
    renderer.setParams({ emptySpaceSkipping: true });
    renderer.render();
    const labelled = o.labels ? await loadBenchLabels(renderer, base) : null;
    const labels = labelled
      ? timeLabels(renderer, labelled, o, initialWindow(tessera.manifest), (draw) => warmFrame(tessera.gl, draw))
      : null;
    let screenshot = tessera.canvas.toDataURL('image/png');
    const slices = timeSlices(renderer, tessera.manifest, o, summary(times.skip).medianFrameMs);
    if (slices.screenshot) screenshot = slices.screenshot;
    const result: CompareResult = {
      tessera: tesseraTiming(tessera, times.skip, o, tesseraCoverage),
      tesseraNoSkipping: timing(times.plain, tessera, o),
      screenshot,
      slices: slices.timing,
      ...(labels ? { labels } : {}),
    };
    // NiiVue's and vtk.js's ray steps are set to one sample per voxel crossed, as Tessera's.
    for (const [peer, subject] of peers) result[peer] = timing(times.peers.get(peer)!, subject, o, subject.coverage);
    const camera = renderer.camera;
    renderer.dispose();
    // The price of gradients taken in the shader (no memory) against precomputed ones, where both can be had.
    if (o.lighting && result.tessera.gradients === 'texture') {
      const shader = await openTessera(base, o, 'shader');
      shader.renderer.setCamera(camera);
      const shaderTimes: number[] = [];
      for (let i = 0; i < o.frames; i++) shaderTimes.push(warmFrame(shader.gl, shader.draw));
      result.tesseraShaderGradients = timing(shaderTimes, shader, o, coverage(shader.gl));
      shader.renderer.dispose();
    }
    return result;
  },

  /**
   * A peer alone on the page, zoomed to cover `target` (Tessera's coverage, from its own page):
   * for volumes too large for two renderers' copies at once. (Tessera alone is `compare` with no peers.)
   */
  async single(peer: Peer, base: string, niftiUrl: string, o: BenchOptions, target = 0): Promise<Timing> {
    const manifest = (await (await fetch(`${base}/manifest.json`)).json()) as MontageManifest;
    const subject = await openPeer(peer, niftiUrl, o, manifest, target);
    const times: number[] = [];
    for (let i = 0; i < o.frames; i++) times.push(warmFrame(subject.gl, subject.draw));
    return timing(times, subject, o, coverage(subject.gl));
  },

  /** The renderer string the page's WebGL2 runs on (to tell a real GPU from SwiftShader). */
  gpu(): { renderer: string; vendor: string } {
    const gl = document.createElement('canvas').getContext('webgl2');
    if (!gl) return { renderer: 'no WebGL2', vendor: '' };
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    return {
      renderer: String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER)),
      vendor: String(gl.getParameter(info ? info.UNMASKED_VENDOR_WEBGL : gl.VENDOR)),
    };
  },
};

/**
 * The slice views on the benchmark's renderer (the same texture): one view filling the canvas at
 * square millimetre pixels, and the 2×2 layout redrawn whole and as during a crosshair drag.
 */
function timeSlices(
  renderer: Renderer,
  manifest: MontageManifest,
  o: BenchOptions,
  frameMs: number,
): { timing: SliceTiming | null; screenshot?: string } {
  if (!o.mpr && !o.layout) return { timing: null };
  const volume = renderer.volume!;
  const gl = renderer.gl;
  const window = initialWindow(manifest);
  const crosshair = o.position ?? volumeCentre(volume);
  const turned = o.rotate ? turnPlanes(STANDARD_PLANES, o.rotate.axis, (o.rotate.degrees * Math.PI) / 180) : undefined;
  const slice = (plane: SlicePlane, rect: Rect, thick?: ThickSlice, rotation = turned) =>
    renderer.renderSlice(
      {
        frame: sliceFrame(volume, plane, crosshair, FITTED, rect.width, rect.height, rotation),
        window,
        nearest: false,
        ...(thick ? { thick } : {}),
      },
      rect,
    );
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
    if (o.rotate) timing.rotate = { ...o.rotate, standardSliceMs: median(() => slice(plane, whole, undefined, STANDARD_PLANES)) };
    if (o.thick) {
      const medianMs = median(() => slice(plane, whole, o.thick));
      timing.thick = { ...o.thick, medianMs, toSlice: medianMs / timing.medianSliceMs, toFrame: medianMs / frameMs };
    }
    slice(plane, whole, o.thick);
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
