// The render benchmark's page: Tessera and NiiVue on the same volume, the same canvas size, timed
// the same way (a frame, then a 1-pixel readPixels so the GPU has finished). window.tesseraBench.
import { Niivue } from '@niivue/niivue';
import { standardView, type Projection, type StandardView } from '../raycaster/camera';
import { loadMontagePages } from '../raycaster/loader';
import type { MontageManifest } from '../../../contracts/montage';
import { DEFAULT_PARAMS, type Mode } from '../raycaster/render-params';
import { createRenderer, type Renderer } from '../raycaster/renderer';
import { sampleTable, TABLE_SIZE, type TransferFunction } from '../raycaster/transfer-function';

export interface BenchOptions {
  width: number;
  height: number;
  frames: number;
  mode: Mode;
  view: StandardView;
  projection: Projection;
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
  async compare(base: string, niftiUrl: string, o: BenchOptions): Promise<{ tessera: Timing; tesseraNoSkipping: Timing; niivue: Timing; screenshot: string }> {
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
    const screenshot = tessera.canvas.toDataURL('image/png');
    const gpuBytes = renderer.gpuBytes();
    renderer.dispose();
    const common = { samplesPerVoxel: 1, canvas: `${o.width}x${o.height}` };
    return {
      tessera: { ...summary(times.skip), firstFrameMs: tessera.firstFrameMs, ...common, gpuBytes, coverage: tesseraCoverage },
      tesseraNoSkipping: { ...summary(times.plain), firstFrameMs: tessera.firstFrameMs, ...common },
      // NiiVue's ray step is fixed by its shader: one sample per voxel crossed.
      niivue: { ...summary(times.niivue), firstFrameMs: niivue.firstFrameMs, ...common, coverage: niivueCoverage },
      screenshot,
    };
  },
};

declare global {
  interface Window {
    tesseraBench: typeof bench;
  }
}
window.tesseraBench = bench;
document.body.dataset['benchReady'] = 'true';
