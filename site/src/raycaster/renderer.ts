import type { MontageManifest } from '../../../contracts/montage';
import { standardView, type CameraState } from './camera';
import { planFrame, switches, type Box } from './frame-plan';
import { createEntryPass, type EntryPass } from './gl/entry-pass';
import { beginMontageUpload, type MontageUpload } from './gl/montage-upload';
import { createVolumeSlot, type VolumeOnGpu } from './gl/volume-slot';
import { withIncludes } from './gl/program';
import { createProgramCache, type ProgramCache } from './gl/program-cache';
import vertexSource from './gl/raycast.vert.glsl?raw';
import raycastSource from './gl/raycast.frag.glsl?raw';
import { createLabelLayer, type LabelLayer } from './gl/label-layer';
import { createSizedTarget, type SizedTarget } from './gl/sized-target';
import { createSlicePass, type SlicePass } from './gl/slice-pass';
import { createTableTexture, tableFormat, uploadGradients } from './gl/textures';
import { applyUniforms } from './gl/uniforms';
import volumeSource from './gl/volume.glsl?raw';
import labelsSource from './gl/labels.glsl?raw';
import { volumeGradients } from './gradients';
import { DEFAULT_MAX_TEXTURE_BYTES, deviceBudget, type GpuLimits, type VolumePlan } from './limits';
import { DEFAULT_PARAMS, type RenderParams, type ShininessRun } from './render-params';
import { centredOrigin } from './slice-geometry';
import { planSlice, type Rect, type SliceDraw } from './slice-plan';
import { labelOccupancy } from './label-bricks';
import type { LabelOccupancy, TfTables } from './tf-tables';
import { TABLE_SIZE, type TransferFunction, type ValueDomain } from './transfer-function';
import { arrayReader, type LoadedVolume, type VolumeData } from './volume-data';
import type { DecodedPage } from './page-decode';

export type { MontageUpload } from './gl/montage-upload';
export type { LoadedVolume } from './volume-data';

const fragmentSource = withIncludes(raycastSource, { 'volume.glsl': volumeSource, 'labels.glsl': labelsSource });

export interface FrameStats {
  lastMs: number;
  frames: number;
  /** The last frame's shader switches (the program variant), as `NAME=value` pairs. */
  program: string;
}

/** Programs kept compiled at most (least recently used ones go). */
const MAX_PROGRAMS = 24;

export interface Renderer {
  readonly gl: WebGL2RenderingContext;
  /** A volume whose codes are in JavaScript (synthetic or decoded elsewhere). */
  setVolumeData(volume: VolumeData, domain?: ValueDomain, limits?: Partial<GpuLimits>): void;
  /**
   * Decoded montage pages, uploaded without touching voxels in JavaScript (beginMontage, all at
   * once). A volume too large for this GPU's 3D textures or the memory budget is downsampled
   * instead, and `notice` says so.
   */
  setMontage(manifest: MontageManifest, pages: DecodedPage[], limits?: Partial<GpuLimits>): void;
  /**
   * Starts a montage: its textures are made now (the current volume stays shown until `finish`),
   * then each page is uploaded as it is decoded and may be closed at once, so no more than the
   * pages in flight are held beside the textures.
   */
  beginMontage(manifest: MontageManifest, limits?: Partial<GpuLimits>): MontageUpload;
  /** A volume held in JavaScript (its `codes`) again, after a lost context, as it was: geometry, domain, notice. */
  restoreVolume(volume: LoadedVolume, notice: string | null): void;
  /** A message for the user about the current volume (downsampled to fit), or null. */
  readonly notice: string | null;
  /** How the current volume sits on the GPU: resolution factor, slabs, gradients. */
  readonly plan: VolumePlan | null;
  /** The limits a montage is planned with when the caller names none: the device's, and the budget set here. */
  limits(): GpuLimits;
  /** The graphics memory budget for volumes (clamped by the caller; takes effect at the next volume). */
  setBudget(bytes: number): void;
  setTransferFunction(tf: TransferFunction): void;
  setParams(params: Partial<RenderParams>): void;
  setCamera(camera: CameraState): void;
  readonly params: RenderParams;
  readonly camera: CameraState;
  readonly volume: LoadedVolume | null;
  /** The precomputed gradient bytes (what the CPU reference needs too). */
  gradients(): Uint8Array;
  /** The texture-space box around the bricks the current transfer function leaves visible (null: none). */
  occupiedBox(): Box;
  /** Tables of the current TF and step (what the CPU reference needs too). */
  tables(): { tf: Float32Array; preintegrated: Float32Array; post: Float32Array };
  /**
   * Draws a frame; with `scale` < 1 at that fraction of the resolution and twice the step (while
   * dragging); into `rect` of the drawing buffer (device pixels from its lower-left) or all of it.
   */
  render(options?: { scale?: number; rect?: Rect }): void;
  /** Draws a slice view (or the all-slices montage) into `rect` from the same volume texture. */
  renderSlice(draw: SliceDraw, rect: Rect): void;
  /** The segmentation the slice views draw over the grey (on the volume's grid; drawn only while the grids agree). */
  readonly labels: LabelLayer;
  /** Clears the whole drawing buffer to transparent (after the views moved). */
  clear(): void;
  /** The drawing buffer's pixels (RGBA, rows bottom-up), all of it or one rectangle. */
  readPixels(rect?: Rect): Uint8Array;
  stats(): FrameStats;
  /** Bytes of GPU memory held now: volume, gradients, segmentation, tables, brick grid, the reduced-resolution target and the entry pass. */
  gpuBytes(): number;
  dispose(): void;
}

/** Largest 3D texture side. */
export function textureLimits(gl: WebGL2RenderingContext): { max3d: number } {
  return { max3d: gl.getParameter(gl.MAX_3D_TEXTURE_SIZE) as number };
}

/** This browser (or its settings) gives no WebGL2 context. */
export class WebGL2UnavailableError extends Error {
  override name = 'WebGL2UnavailableError';
  constructor() {
    super('WebGL2 is not available in this browser');
  }
}

/** What a frame is drawn with: the context and the renderer's fixed GL objects. */
interface FrameResources {
  gl: WebGL2RenderingContext;
  programs: ProgramCache;
  vao: WebGLVertexArrayObject | null;
  entryPass: EntryPass;
  lowRes: SizedTarget;
  preintTexture: WebGLTexture;
  postTexture: WebGLTexture;
}

/** The texture unit of a segmentation's codes (its colours on the next): after the slabs. */
const LABEL_UNIT = 6;

/** A segmentation is drawn only over the grid it is on (not over a coarse level's, nor a reduced one's). */
const onGrid = (labels: LabelLayer, gpu: VolumeOnGpu): boolean =>
  labels.data !== null && labels.data.dims.every((n, a) => n === gpu.volume.dims[a]);

/** The bricks a segmentation shown in the 3D view occupies (none when it is not shown there, or on another grid). */
function labelOccupancyOf(labels: LabelLayer, gpu: VolumeOnGpu): LabelOccupancy | null {
  const bricks = labels.view3d && onGrid(labels, gpu) ? labels.bricks(gpu.ranges.size) : null;
  return bricks ? { flags: labelOccupancy(bricks, labels.shown), alone: labels.view3d!.context === 0 } : null;
}

/** One slice view: the volume's textures and the segmentation's, and the plan's program and uniforms. */
function drawSlice(gl: WebGL2RenderingContext, pass: SlicePass, gpu: VolumeOnGpu, labels: LabelLayer, slice: SliceDraw, rect: Rect): void {
  const { labels: wanted, ...bare } = slice;
  const plan = planSlice(gpu.volume, onGrid(labels, gpu) && wanted ? { ...bare, labels: wanted } : bare, rect);
  pass.draw(
    (uniforms, first) => {
      bindVolume(gl, gpu, uniforms, first);
      // Always on their own units, so no two sampler types ever share one.
      labels.bind(uniforms, LABEL_UNIT);
      applyUniforms(gl, uniforms, gpu.uniforms);
    },
    { ...plan.defines, SLABS: gpu.defines['SLABS']! },
    plan.uniforms,
    rect,
    plan.rect,
  );
}

/** The volume's slab textures, on the units after `first`. */
function bindVolume(gl: WebGL2RenderingContext, gpu: VolumeOnGpu, uniforms: Map<string, WebGLUniformLocation>, first: number): void {
  ['uVolume', 'uVolume1', 'uVolume2', 'uVolume3'].forEach((name, i) => {
    gl.activeTexture(gl.TEXTURE0 + first + i);
    gl.bindTexture(gl.TEXTURE_3D, gpu.codes[i] ?? null);
    const location = uniforms.get(name);
    if (location) gl.uniform1i(location, first + i);
  });
}

/**
 * Executes one frame's plan (planFrame decides it all before any GL call): into `area` of the
 * drawing buffer, or at reduced size offscreen and scaled up. Returns the program's key and the
 * shininess run the plan carries on.
 */
function drawFrame(
  r: FrameResources,
  gpu: VolumeOnGpu,
  tables: TfTables,
  view: { params: RenderParams; camera: CameraState; shininessRun: ShininessRun; scale: number; area: Rect; labels: LabelLayer },
): { program: string; shininessRun: ShininessRun } {
  const { gl, entryPass } = r;
  const { volume } = gpu;
  const { params, area } = view;
  if (params.lighting.enabled && !gpu.gradients && gpu.plan.gradients === 'texture')
    gpu.gradients = uploadGradients(gl, volume.dims, volumeGradients(volume));
  const plan = planFrame({
    volume,
    params,
    camera: view.camera,
    canvas: area,
    scale: view.scale,
    bricks: gpu.bricks ? { size: gpu.ranges.size, counts: gpu.ranges.counts } : null,
    occupied: tables.occupied,
    entryTriangles: entryPass.triangles,
    visible: tables.visible,
    shininessRun: view.shininessRun,
    labels: onGrid(view.labels, gpu) ? view.labels.view3d : null,
  });
  const { viewport } = plan;
  const target = plan.reduced ? r.lowRes.at(viewport.width, viewport.height) : null;
  const entryTexture = plan.entryPass ? entryPass.draw(plan.toClip!, plan.extentMm, viewport.width, viewport.height) : null;
  const origin = plan.uniforms['uOrigin']!.value as [number, number];
  gl.bindFramebuffer(gl.FRAMEBUFFER, target?.framebuffer ?? null);
  gl.viewport(origin[0], origin[1], viewport.width, viewport.height);
  gl.enable(gl.SCISSOR_TEST);
  gl.scissor(origin[0], origin[1], viewport.width, viewport.height);
  const extra = gpu.defines;
  const program =
    (plan.preferredDefines ? r.programs.ifReady({ ...plan.preferredDefines, ...extra }) : null) ??
    r.programs.get({ ...plan.defines, ...extra });
  gl.useProgram(program.program);
  gl.bindVertexArray(r.vao);
  const textures: Array<[string, number, WebGLTexture | null]> = [
    ['uPreint', gl.TEXTURE_2D, r.preintTexture],
    ['uPost', gl.TEXTURE_2D, r.postTexture],
    ['uBricks', gl.TEXTURE_3D, gpu.bricks],
    ['uGradients', gl.TEXTURE_3D, gpu.gradients],
    ['uEntry', gl.TEXTURE_2D, entryTexture],
  ];
  textures.forEach(([name, kind, texture], unit) => {
    gl.activeTexture(gl.TEXTURE0 + unit);
    gl.bindTexture(kind, texture);
    const location = program.uniforms.get(name);
    if (location) gl.uniform1i(location, unit);
  });
  bindVolume(gl, gpu, program.uniforms, textures.length);
  // After the four slab units, whether or not this variant reads them (no two sampler types share a unit).
  view.labels.bind(program.uniforms, textures.length + 4);
  applyUniforms(gl, program.uniforms, plan.uniforms);
  applyUniforms(gl, program.uniforms, gpu.uniforms);
  gl.clearColor(0, 0, 0, 0);
  gl.clear(gl.COLOR_BUFFER_BIT);
  gl.disable(gl.SCISSOR_TEST);
  if (!plan.empty) gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
  if (target) {
    gl.bindFramebuffer(gl.READ_FRAMEBUFFER, target.framebuffer);
    gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
    gl.blitFramebuffer(
      0,
      0,
      viewport.width,
      viewport.height,
      area.x,
      area.y,
      area.x + area.width,
      area.y + area.height,
      gl.COLOR_BUFFER_BIT,
      gl.LINEAR,
    );
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }
  return { program: program.key, shininessRun: plan.shininessRun };
}

/** The renderer's fixed GL objects; the usual program variant is compiled now, so a shader that does not compile fails here rather than at a frame. */
function createFrameResources(gl: WebGL2RenderingContext): FrameResources {
  const programs = createProgramCache(gl, vertexSource, fragmentSource, MAX_PROGRAMS);
  programs.get(switches(DEFAULT_PARAMS, false, true, true));
  return {
    gl,
    programs,
    vao: gl.createVertexArray(),
    entryPass: createEntryPass(gl),
    // The reduced-resolution target used while the user drags (adaptive quality).
    lowRes: createSizedTarget(gl, 'colour'),
    preintTexture: createTableTexture(gl, TABLE_SIZE, TABLE_SIZE),
    postTexture: createTableTexture(gl, TABLE_SIZE, 1),
  };
}

/** The tables of no volume (what the CPU reference is given before one is loaded). */
const emptyTables = () => ({
  tf: new Float32Array(TABLE_SIZE * 4),
  preintegrated: new Float32Array(TABLE_SIZE * TABLE_SIZE * 4),
  post: new Float32Array(TABLE_SIZE * 4),
});

/** Creates a renderer on a canvas; throws WebGL2UnavailableError when WebGL2 is missing. */
export function createRenderer(canvas: HTMLCanvasElement | OffscreenCanvas): Renderer {
  const gl = canvas.getContext('webgl2', {
    antialias: false,
    premultipliedAlpha: true,
    preserveDrawingBuffer: true,
  }) as WebGL2RenderingContext | null;
  if (!gl) throw new WebGL2UnavailableError();
  const resources = createFrameResources(gl);
  const { programs, vao, entryPass, lowRes, preintTexture, postTexture } = resources;
  let slicePass: SlicePass | null = null;
  // The labels' texture is no deeper than the volume's slabs (a plan's limits hold for both).
  const labelDepth = () => (slot.current ? Math.max(1, ...slot.current.plan.slabs.map((s) => s.count)) : Infinity);
  const labels = createLabelLayer(gl, () => slot.staleTables(), labelDepth);
  const stats: FrameStats = { lastMs: 0, frames: 0, program: '' };
  const slot = createVolumeSlot(gl, resources);
  let tf: TransferFunction = [];
  let params: RenderParams = structuredClone(DEFAULT_PARAMS);
  let camera: CameraState = standardView('anterior');
  let shininessRun: ShininessRun = { value: NaN, frames: 0 };
  const tablesOf = (gpu: VolumeOnGpu) => slot.tablesOf(gpu, tf, params.stepVoxels, () => labelOccupancyOf(labels, gpu));

  // A quarter of the memory the browser reports (limits.ts defaultBudget), until setBudget says otherwise.
  let budgetBytes = deviceBudget();
  const deviceLimits = (): GpuLimits => ({
    max3d: textureLimits(gl).max3d,
    budgetBytes,
    maxTextureBytes: DEFAULT_MAX_TEXTURE_BYTES,
    gradients: 'auto',
  });
  /** The limits for a volume held in JavaScript: the device's, with no budget (it is shown as it is). */
  const dataLimits = (limits: Partial<GpuLimits> = {}): GpuLimits => ({ ...deviceLimits(), budgetBytes: Infinity, ...limits });
  const whole = (): Rect => ({ x: 0, y: 0, width: gl.drawingBufferWidth, height: gl.drawingBufferHeight });

  return {
    gl,
    get params() {
      return params;
    },
    get camera() {
      return camera;
    },
    get volume() {
      return slot.current?.volume ?? null;
    },
    get notice() {
      return slot.notice;
    },
    labels,
    get plan() {
      return slot.current?.plan ?? null;
    },
    limits: deviceLimits,
    setBudget(bytes) {
      budgetBytes = bytes;
    },
    setVolumeData(data, domain, limits = {}) {
      const { dims, spacing, axes, codes } = data;
      const reader = arrayReader(codes, dims);
      const volume = { dims, spacing, axes, codes, reader, origin: data.origin ?? centredOrigin(data), sixteenBit: data.codeMax === 65535 };
      slot.adoptData({ ...volume, domain: domain ?? { min: 0, max: 1 } }, dataLimits(limits), null);
    },
    restoreVolume(volume, message) {
      if (!volume.codes) throw new Error('a volume held only in its textures is loaded again, not restored');
      slot.adoptData({ ...volume }, dataLimits(), message);
    },
    setMontage(manifest, pages, limits = {}) {
      const upload = this.beginMontage(manifest, limits);
      pages.forEach((page, i) => upload.page(i, page));
      upload.finish();
    },
    beginMontage(manifest, limits = {}) {
      const device = deviceLimits();
      return beginMontageUpload(
        gl,
        manifest,
        { ...device, ...limits, max3d: Math.min(limits.max3d ?? Infinity, device.max3d) },
        slot.adopt,
      );
    },
    setTransferFunction(next) {
      tf = next;
      slot.staleTables();
    },
    setParams(next) {
      if (next.stepVoxels !== undefined && !(next.stepVoxels > 0)) throw new Error('stepVoxels must be positive');
      if (next.stepVoxels !== undefined && next.stepVoxels !== params.stepVoxels) slot.staleTables();
      params = { ...params, ...next, lighting: { ...params.lighting, ...next.lighting }, clip: { ...params.clip, ...next.clip } };
    },
    setCamera(next) {
      camera = next;
    },
    gradients() {
      if (!slot.current) throw new Error('no volume');
      return slot.gradients(slot.current);
    },
    occupiedBox() {
      return slot.current ? tablesOf(slot.current).occupied : null;
    },
    tables() {
      if (!slot.current) return emptyTables();
      const { tf: table, preintegrated, post } = tablesOf(slot.current);
      return { tf: table, preintegrated, post };
    },
    render(options = {}) {
      const current = slot.current;
      if (!current || gl.isContextLost()) return;
      const started = performance.now();
      const view = { params, camera, shininessRun, scale: options.scale ?? 1, area: options.rect ?? whole(), labels };
      const drawn = drawFrame(resources, current, tablesOf(current), view);
      shininessRun = drawn.shininessRun;
      stats.program = drawn.program;
      stats.lastMs = performance.now() - started;
      stats.frames++;
    },
    renderSlice(slice, rect) {
      const gpu = slot.current;
      if (!gpu || gl.isContextLost()) return;
      slicePass ??= createSlicePass(gl);
      drawSlice(gl, slicePass, gpu, labels, slice, rect);
    },
    clear() {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.disable(gl.SCISSOR_TEST);
      gl.clearColor(0, 0, 0, 0);
      gl.clear(gl.COLOR_BUFFER_BIT);
    },
    readPixels(rect = whole()) {
      const out = new Uint8Array(rect.width * rect.height * 4);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.readPixels(rect.x, rect.y, rect.width, rect.height, gl.RGBA, gl.UNSIGNED_BYTE, out);
      return out;
    },
    stats: () => ({ ...stats }),
    gpuBytes() {
      const tableBytes = TABLE_SIZE * (TABLE_SIZE + 1) * tableFormat(gl).bytesPerTexel;
      return slot.bytes() + labels.bytes() + tableBytes + lowRes.bytes() + entryPass.bytes();
    },
    dispose() {
      slot.release();
      labels.release();
      for (const t of [preintTexture, postTexture]) gl.deleteTexture(t);
      lowRes.dispose();
      slicePass?.dispose();
      programs.dispose();
      entryPass.dispose();
      gl.deleteVertexArray(vao);
    },
  };
}
