// The renderer's lab page: drives the raycaster on synthetic volumes and montages for the
// end-to-end pixel tests and the render benchmark (window.tesseraLab).
import { orbit, standardView, zoomBy, type CameraState, type StandardView, type Projection } from '../raycaster/camera';
import { compareImages, renderReference } from '../raycaster/cpu-reference';
import type { Vec3 } from '../../../contracts/montage';
import { DEFAULT_PARAMS, type RenderParams } from '../raycaster/render-params';
import { createRenderer, type Renderer } from '../raycaster/renderer';
import type { GpuLimits } from '../raycaster/limits';
import type { TransferFunction } from '../raycaster/transfer-function';
import { allCodes, syntheticVolume, type VolumeData } from '../raycaster/volume-data';
import { fromUrls, loadMontagePages } from '../raycaster/dom/loader';
import { loadProgressively } from '../raycaster/dom/progressive';
import { createInteractiveView, type InteractiveView } from '../raycaster/dom/interactive-view';
import type { MontageManifest } from '../../../contracts/montage';
import { PATTERNS } from './lab-patterns';
import {
  edgeLetters,
  FITTED,
  patientToScreen,
  sliceFrame,
  volumeCentre,
  voxelToPatient,
  type PlaneRotation,
  type SlicePlane,
} from '../raycaster/slice-geometry';
import { montageGrid, type SliceDraw } from '../raycaster/slice-plan';
import { sliceReference } from '../raycaster/slice-reference';
import type { ThickSlice } from '../raycaster/thick-slice';
import type { LabelData } from '../raycaster/gl/label-layer';

/** A slice view of a synthetic volume, drawn on the GPU and by the CPU reference. */
export interface SliceSpec {
  pattern: keyof typeof PATTERNS | 'orientation' | 'markers';
  dims: Vec3;
  spacing?: Vec3;
  axes?: [Vec3, Vec3, Vec3];
  origin?: Vec3;
  sixteenBit?: boolean;
  /** A plane through the crosshair (voxel indices), or the all-slices montage. */
  plane: SlicePlane | 'slices';
  crosshair?: Vec3;
  zoom?: number;
  size?: [number, number];
  /** Normalised sample values drawn black and white (default 0..1). */
  window?: [number, number];
  nearest?: boolean;
  raw?: boolean;
  /** A thick slice through the plane. */
  thick?: ThickSlice;
  /** The lab's segmentation (labLabels) over the grey, filled or outlined. */
  labels?: 'fill' | 'outline';
  /** The planes turned about the crosshair (a unit quaternion x, y, z, w): an oblique plane. */
  rotation?: PlaneRotation;
  /** The `markers` pattern: balls of 2.5 mm radius at these offsets (mm) from the volume's centre, codes 250, 170, 90, … */
  markers?: Vec3[];
}

/** The markers phantom's codes, in the order of its markers; its background is 20. */
export const MARKER_CODES = [250, 170, 90, 130, 210];

/** The code of the markers phantom at a patient point (its offset from the volume's centre). */
function markerCode(offset: Vec3, markers: readonly Vec3[]): number {
  const k = markers.findIndex((m) => Math.hypot(offset[0] - m[0], offset[1] - m[1], offset[2] - m[2]) <= 2.5);
  return k < 0 ? 20 : MARKER_CODES[k % MARKER_CODES.length]!;
}

/** Where the pixels of each code lie in a read-back image (their centroid from the top-left, and how many). */
function centroids(gpu: Uint8Array, width: number, height: number, codes: Record<string, number>) {
  const out: Record<string, { x: number; y: number; count: number }> = {};
  for (const [name, value] of Object.entries(codes)) {
    let sx = 0;
    let sy = 0;
    let count = 0;
    for (let i = 0; i < width * height; i++) {
      if (Math.abs(gpu[4 * i]! - value) > 2) continue;
      sx += (i % width) + 0.5;
      sy += height - Math.floor(i / width) - 0.5;
      count++;
    }
    out[name] = { x: sx / count, y: sy / count, count };
  }
  return out;
}

/**
 * The orientation phantom, in patient terms whatever the storage order: a faint ball (round in
 * millimetres, of radius 0.9 `radius`), with markers inside it at the patient's right (code 250),
 * anterior (170) and superior (90) sides.
 */
function orientationCode(p: Vec3, radius: number): number {
  const [x, y, z] = p.map((v) => v / radius) as Vec3;
  if (Math.hypot(x, y, z) >= 0.9) return 0;
  if (x > 0.5 && Math.abs(y) < 0.3) return 250;
  if (y > 0.5 && Math.abs(x) < 0.3) return 170;
  if (z > 0.5 && Math.abs(x) < 0.3 && Math.abs(y) < 0.3) return 90;
  return 40;
}

export interface SyntheticSpec {
  pattern: keyof typeof PATTERNS;
  dims: Vec3;
  spacing?: Vec3;
  sixteenBit?: boolean;
  /** Added to every code after scaling (16-bit one-unit tests). */
  offset?: number;
  tf: TransferFunction;
  params?: Partial<RenderParams>;
  view?: StandardView;
  projection?: Projection;
  /** Turns the standard view by (yaw, pitch) radians. */
  orbit?: [number, number];
  /** Zooms the view by this factor (> 1 closer; large enough puts the eye inside the volume). */
  zoom?: number;
  size?: [number, number];
  /** Frames drawn before the one compared (a shininess settles into its own program after a few). */
  frames?: number;
  /** Limits the volume is planned with (slabs, gradients in the shader). */
  limits?: Partial<GpuLimits>;
  /** A segmentation over it: a centred ball cut in three segments along z (they cross slab borders), drawn in 2D and 3D. */
  labels?: boolean;
}

/** The lab's segmentation: code 1, 2 or 3 in the thirds along z of a ball of 0.4 the shortest side; colours red, green, blue. */
function labLabels(dims: Vec3): LabelData {
  const [nx, ny, nz] = dims;
  const radius = 0.4 * Math.min(nx, ny, nz);
  const codes = new Uint8Array(nx * ny * nz);
  for (let z = 0; z < nz; z++)
    for (let y = 0; y < ny; y++)
      for (let x = 0; x < nx; x++)
        if (Math.hypot(x - nx / 2, y - ny / 2, z - nz / 2) < radius)
          codes[x + nx * (y + ny * z)] = 1 + Math.min(2, Math.floor((3 * z) / nz));
  return { dims, codes, sixteen: false, segments: 3 };
}
const LAB_LABEL_COLOURS = Uint8Array.from([0, 0, 0, 0, 230, 40, 40, 255, 40, 200, 60, 255, 40, 80, 230, 255]);
const LAB_SLICE_LABELS = { opacity: 0.7, outline: false, sixteen: false };

function cameraFor(spec: Pick<SyntheticSpec, 'view' | 'projection' | 'orbit' | 'zoom'>): CameraState {
  const [yaw, pitch] = spec.orbit ?? [0, 0];
  return zoomBy(orbit(standardView(spec.view ?? 'anterior', spec.projection ?? 'perspective'), yaw, pitch), spec.zoom ?? 1);
}

const canvas = document.getElementById('lab-canvas') as HTMLCanvasElement;
let renderer: Renderer | null = null;
let interactiveView: InteractiveView | null = null;
let loseExtension: WEBGL_lose_context | null = null;

function volumeFor(spec: SyntheticSpec): VolumeData {
  const codeMax = spec.sixteenBit ? 65535 : 255;
  const f = PATTERNS[spec.pattern]!;
  return syntheticVolume(
    spec.dims,
    spec.spacing ?? [1, 1, 1],
    codeMax,
    (x, y, z) => f(x, y, z, spec.dims) * (spec.sixteenBit ? 60000 : 255) + (spec.offset ?? 0),
  );
}

function setUp(spec: SyntheticSpec): { volume: VolumeData; params: RenderParams } {
  const [width, height] = spec.size ?? [96, 96];
  canvas.width = width;
  canvas.height = height;
  renderer ??= createRenderer(canvas);
  const volume = volumeFor(spec);
  renderer.setVolumeData(volume, { min: 0, max: 1 }, spec.limits);
  renderer.setTransferFunction(spec.tf);
  const params: RenderParams = { ...structuredClone(DEFAULT_PARAMS), jitter: false, ...spec.params };
  renderer.setParams(params);
  renderer.setCamera(cameraFor(spec));
  renderer.labels.set(spec.labels ? labLabels(volume.dims) : null);
  if (spec.labels) {
    renderer.labels.setColours(LAB_LABEL_COLOURS);
    renderer.labels.view3d = { opacity: 0.6, context: 0.15 };
  } else renderer.labels.view3d = null;
  return { volume, params: renderer.params };
}

const lab = {
  /** Renders on the GPU and with the CPU reference; returns how closely they agree. */
  compare(spec: SyntheticSpec) {
    const { volume, params } = setUp(spec);
    for (let i = 0; i < (spec.frames ?? 1); i++) renderer!.render();
    const gpu = renderer!.readPixels();
    const cpu = renderReference(volume, renderer!.camera, params, renderer!.tables(), canvas.width, canvas.height, renderer!.gradients());
    const covered = cpu.reduce((n, v, i) => n + (i % 4 === 3 && v > 0 ? 1 : 0), 0) / (canvas.width * canvas.height);
    return { ...compareImages(cpu, gpu), covered, program: renderer!.stats().program };
  },
  /**
   * The same volume drawn whole and split into slabs (limits.maxTextureBytes), in the 3D view and
   * in a slice view across the slab borders: how closely the two agree, and the slabs used.
   */
  split(spec: SyntheticSpec, limits: Partial<GpuLimits>, slice: { plane: SlicePlane; crosshair: Vec3 }) {
    const draw = (l: Partial<GpuLimits> | undefined) => {
      setUp({ ...spec, limits: { ...spec.limits, ...l } });
      renderer!.render();
      const frame = renderer!.readPixels();
      const v = renderer!.volume!;
      const rect = { x: 0, y: 0, width: canvas.width, height: canvas.height };
      renderer!.renderSlice(
        {
          frame: sliceFrame(v, slice.plane, voxelToPatient(v, slice.crosshair), FITTED, rect.width, rect.height),
          window: [0, 1],
          nearest: false,
          ...(spec.labels ? { labels: LAB_SLICE_LABELS } : {}),
        },
        rect,
      );
      return {
        frame,
        slice: renderer!.readPixels(),
        slabs: renderer!.plan!.slabs,
        program: renderer!.stats().program,
        labelFold: renderer!.labels.fold,
      };
    };
    const whole = draw(undefined);
    const split = draw(limits);
    const covered = whole.frame.reduce((n, v, i) => n + (i % 4 === 3 && v > 0 ? 1 : 0), 0) / (canvas.width * canvas.height);
    return {
      frame: compareImages(whole.frame, split.frame),
      slice: compareImages(whole.slice, split.slice),
      slabs: split.slabs,
      wholeSlabs: whole.slabs,
      labelFolds: [whole.labelFold, split.labelFold],
      /** The split slice's share of strongly coloured pixels (a segment's colour over the grey). */
      coloured:
        split.slice.reduce(
          (n, _, i) =>
            i % 4 === 0 &&
            Math.max(split.slice[i]!, split.slice[i + 1]!, split.slice[i + 2]!) -
              Math.min(split.slice[i]!, split.slice[i + 1]!, split.slice[i + 2]!) >
              60
              ? n + 1
              : n,
          0,
        ) /
        (split.slice.length / 4),
      program: split.program,
      covered,
    };
  },
  /** The GPU image only, as a plain array (RGBA, rows bottom-up). */
  gpu(spec: SyntheticSpec): number[] {
    setUp(spec);
    renderer!.render();
    return Array.from(renderer!.readPixels());
  },
  /** Pre-integrated and post-classified renderings at a step against a 16× finer ground truth (CPU). */
  classificationQuality(spec: SyntheticSpec) {
    const { volume, params } = setUp(spec);
    const [width, height] = spec.size ?? [96, 96];
    const image = (p: Partial<RenderParams>) => {
      renderer!.setParams(p);
      return renderReference(volume, renderer!.camera, renderer!.params, renderer!.tables(), width, height, renderer!.gradients());
    };
    const truth = image({ ...params, classification: 'post', stepVoxels: params.stepVoxels / 16 });
    const pre = image({ classification: 'preintegrated', stepVoxels: params.stepVoxels });
    const post = image({ classification: 'post', stepVoxels: params.stepVoxels });
    return { preintegrated: compareImages(truth, pre).psnr, post: compareImages(truth, post).psnr };
  },
  /**
   * Loads a montage (manifest and pages under `base`), renders it, and compares with the CPU
   * reference on the codes the GPU holds; returns the SHA-256 of those codes too. With `stream`,
   * the pages go up as they are decoded, as the viewer loads a study (loadProgressively), instead
   * of all at once (Renderer.setMontage).
   */
  async montage(
    base: string,
    spec: Omit<SyntheticSpec, 'pattern' | 'dims'>,
    limits: { max3d?: number; budgetBytes?: number } = {},
    stream = false,
  ) {
    const manifest = (await (await fetch(`${base}/manifest.json`)).json()) as MontageManifest;
    const progress: number[] = [];
    const [width, height] = spec.size ?? [96, 96];
    canvas.width = width;
    canvas.height = height;
    renderer ??= createRenderer(canvas);
    if (stream)
      await loadProgressively(
        renderer,
        manifest,
        fromUrls((file) => `${base}/${file}`),
        {},
        limits,
      );
    else
      renderer.setMontage(
        manifest,
        await loadMontagePages(
          manifest,
          (file) => `${base}/${file}`,
          (p) => progress.push(p.loadedBytes / p.totalBytes),
        ),
        limits,
      );
    renderer.setTransferFunction(spec.tf);
    renderer.setParams({ ...structuredClone(DEFAULT_PARAMS), jitter: false, ...spec.params });
    renderer.setCamera(cameraFor(spec));
    renderer.render();
    const gpu = renderer.readPixels();
    const volume = renderer.volume!;
    const data: VolumeData = {
      dims: volume.dims,
      spacing: volume.spacing,
      axes: volume.axes,
      codes: allCodes(volume),
      codeMax: volume.sixteenBit ? 65535 : 255,
    };
    const cpu = renderReference(data, renderer.camera, renderer.params, renderer.tables(), width, height, renderer.gradients());
    const bytes = new Uint8Array(data.codes.buffer as ArrayBuffer, data.codes.byteOffset, data.codes.byteLength);
    const digest = Array.from(new Uint8Array(await crypto.subtle.digest('SHA-256', bytes)), (b) => b.toString(16).padStart(2, '0')).join(
      '',
    );
    const covered = cpu.reduce((n, v, i) => n + (i % 4 === 3 && v > 0 ? 1 : 0), 0) / (width * height);
    return {
      ...compareImages(cpu, gpu),
      covered,
      codesSha256: digest,
      progress,
      domain: volume.domain,
      dims: volume.dims,
      notice: renderer.notice,
    };
  },
  /** Loads a montage into the interactive view (mouse, touch and keyboard; adaptive quality). */
  async interactive(base: string, tf: TransferFunction) {
    const manifest = (await (await fetch(`${base}/manifest.json`)).json()) as MontageManifest;
    const pages = await loadMontagePages(manifest, (file) => `${base}/${file}`);
    interactiveView ??= createInteractiveView(document.getElementById('lab-interactive') as HTMLCanvasElement, {
      onFrame: (stats) => {
        document.body.dataset['frames'] = String(stats.frames);
      },
    });
    interactiveView.setMontage(manifest, pages);
    interactiveView.setTransferFunction(tf);
    interactiveView.redraw();
    return interactiveView.frames();
  },
  viewState() {
    const view = interactiveView!;
    return { camera: view.renderer.camera, frames: view.frames(), nonEmpty: view.renderer.readPixels().some((v) => v > 0) };
  },
  /** A renderer made on a canvas whose context is already lost: what it says. */
  rendererOnLostContext(): { name: string; message: string } | null {
    const lost = document.createElement('canvas');
    lost.getContext('webgl2')?.getExtension('WEBGL_lose_context')?.loseContext();
    try {
      createRenderer(lost);
      return null;
    } catch (err) {
      return { name: (err as Error).name, message: (err as Error).message };
    }
  },
  loseContext(restore: boolean) {
    // A lost context hands out no extensions, so the one that lost it is kept for restoring.
    loseExtension ??= interactiveView!.renderer.gl.getExtension('WEBGL_lose_context');
    const ext = loseExtension;
    if (!ext) return false;
    if (restore) ext.restoreContext();
    else ext.loseContext();
    return true;
  },
  /** A slice view on the GPU (from the raycaster's texture) and by the CPU reference, with the letters at its edges. */
  slice(spec: SliceSpec) {
    const [width, height] = spec.size ?? [96, 96];
    canvas.width = width;
    canvas.height = height;
    renderer ??= createRenderer(canvas);
    const codeMax = spec.sixteenBit ? 65535 : 255;
    const spacing = spec.spacing ?? [1, 1, 1];
    const axes = spec.axes ?? [
      [1, 0, 0],
      [0, 1, 0],
      [0, 0, 1],
    ];
    const geometry = { dims: spec.dims, spacing, axes, origin: spec.origin ?? [0, 0, 0] };
    const centre = volumeCentre(geometry);
    // The largest ball inside the volume: the smallest half extent of the voxel centres, in mm.
    const radius = Math.min(...spec.dims.map((n, a) => ((n - 1) / 2) * spacing[a]!));
    const offset = (x: number, y: number, z: number): Vec3 => {
      const p = voxelToPatient(geometry, [x, y, z]);
      return [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
    };
    const pattern = spec.pattern;
    const code =
      pattern === 'orientation'
        ? (x: number, y: number, z: number) => orientationCode(offset(x, y, z), radius) * (codeMax / 255)
        : pattern === 'markers'
          ? (x: number, y: number, z: number) => markerCode(offset(x, y, z), spec.markers ?? []) * (codeMax / 255)
          : (x: number, y: number, z: number) => PATTERNS[pattern]!(x, y, z, spec.dims) * (spec.sixteenBit ? 60000 : 255);
    const volume = { ...syntheticVolume(spec.dims, spacing, codeMax, code, axes), origin: geometry.origin };
    const domain = { min: 0, max: 1 };
    renderer.setVolumeData(volume, domain);
    const crosshair = spec.crosshair ? voxelToPatient(geometry, spec.crosshair) : centre;
    const window = spec.window ?? [0, 1];
    const draw: SliceDraw =
      spec.plane === 'slices'
        ? { montage: montageGrid(geometry, width, height), window, nearest: spec.nearest ?? true, raw: spec.raw ?? false }
        : {
            frame: sliceFrame(geometry, spec.plane, crosshair, { ...FITTED, zoom: spec.zoom ?? 1 }, width, height, spec.rotation),
            window,
            nearest: spec.nearest ?? true,
            raw: spec.raw ?? false,
            ...(spec.thick ? { thick: spec.thick } : {}),
          };
    const labels = spec.labels ? labLabels(spec.dims) : null;
    renderer.labels.set(labels);
    if (labels) {
      renderer.labels.setColours(LAB_LABEL_COLOURS);
      draw.labels = { ...LAB_SLICE_LABELS, outline: spec.labels === 'outline' };
    }
    renderer.renderSlice(draw, { x: 0, y: 0, width, height });
    const gpu = renderer.readPixels();
    const cpu = sliceReference(volume, domain, draw, width, height, labels ? { codes: labels.codes, colours: LAB_LABEL_COLOURS } : null);
    // Where each marker lands (its pixels' centroid, from the top-left) and the view's letters.
    const markers = !draw.frame
      ? {}
      : spec.pattern === 'orientation'
        ? centroids(gpu, width, height, { right: 250, anterior: 170, superior: 90 })
        : spec.pattern === 'markers'
          ? centroids(
              gpu,
              width,
              height,
              Object.fromEntries((spec.markers ?? []).map((_, k) => [String(k), MARKER_CODES[k % MARKER_CODES.length]!])),
            )
          : {};
    const centreOnScreen = draw.frame ? patientToScreen(draw.frame, crosshair) : null;
    return {
      gpu: Array.from(gpu),
      cpu: Array.from(cpu.pixels),
      border: Array.from(cpu.border),
      width,
      height,
      markers,
      centre: centreOnScreen,
      letters: spec.plane === 'slices' ? null : edgeLetters(spec.plane, spec.rotation),
      mmPerPixel: draw.frame?.mmPerPixel ?? null,
    };
  },
  /** Milliseconds to rebuild the classification tables for a transfer function. */
  tableRebuildMs(spec: SyntheticSpec): number {
    setUp(spec);
    const t = performance.now();
    renderer!.setTransferFunction([...spec.tf]);
    renderer!.tables();
    renderer!.render();
    return performance.now() - t;
  },
};

declare global {
  interface Window {
    tesseraLab: typeof lab;
  }
}
window.tesseraLab = lab;
document.body.dataset['labReady'] = 'true';
