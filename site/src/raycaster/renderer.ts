import { coarseGeometry, type MontageManifest, type Vec3 } from '../../../contracts/montage';
import { brickRanges, type BrickRanges } from './occupancy';
import { standardView, type CameraState } from './camera';
import { decodePageIn2d } from './dom/decode-pages';
import { planFrame, switches, type Box } from './frame-plan';
import { DEFAULT_PARAMS, type RenderParams, type ShininessRun } from './render-params';
import { buildTfTables, type TfTables } from './tf-tables';
import { TABLE_SIZE, type TransferFunction, type ValueDomain } from './transfer-function';
import type { VolumeData } from './volume-data';
import { deviceBudget, DEFAULT_MAX_TEXTURE_BYTES, downsampleCodes, planVolume, type GpuLimits, type VolumePlan } from './limits';
import { createProgramCache } from './gl/program-cache';
import { ContextLostError, withIncludes } from './gl/program';
import {
  createSlabTextures,
  createTableTexture,
  readVolumeCodes,
  tableFormat,
  TextureMemoryError,
  uploadBricks,
  uploadGradients,
  uploadMontagePage,
  uploadTable,
  uploadVolumeData,
} from './gl/textures';
import { createEntryPass } from './gl/entry-pass';
import { createSizedTarget } from './gl/sized-target';
import { createSlicePass, type SlicePass } from './gl/slice-pass';
import { centredOrigin, type PatientGeometry } from './slice-geometry';
import { planSlice, type Rect, type SliceDraw } from './slice-plan';
import { applyUniforms } from './gl/uniforms';
import { gradientBytes } from './gradients';
import vertexSource from './gl/raycast.vert.glsl?raw';
import raycastSource from './gl/raycast.frag.glsl?raw';
import volumeSource from './gl/volume.glsl?raw';
import type { Defines } from './gl/program';
import type { UniformValue } from './frame-plan';

const fragmentSource = withIncludes(raycastSource, { 'volume.glsl': volumeSource });

/** A volume as the renderer holds it: geometry, how codes map to physical values, and the codes. */
export interface LoadedVolume extends PatientGeometry {
  sixteenBit: boolean;
  /** Physical values at normalised sample values 0 and 1. */
  domain: ValueDomain;
  codes: Uint8Array | Uint16Array;
  /** Precomputed gradients (gradients.ts), made the first time lighting is used. */
  gradients?: Uint8Array;
}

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
  setMontage(manifest: MontageManifest, pages: ImageBitmap[], limits?: Partial<GpuLimits>): void;
  /**
   * Starts a montage: its textures are made now (the current volume stays shown until `finish`),
   * then each page is uploaded as it is decoded and may be closed at once, so no more than the
   * pages in flight are held beside the textures.
   */
  beginMontage(manifest: MontageManifest, limits?: Partial<GpuLimits>): MontageUpload;
  /** A volume held in JavaScript again (after a lost context), as it was: geometry, domain, notice. */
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
  /** The drawing buffer's pixels (RGBA, rows bottom-up), all of it or one rectangle. */
  readPixels(rect?: Rect): Uint8Array;
  stats(): FrameStats;
  /** Bytes of GPU memory held now: volume, gradients, tables, brick grid, the reduced-resolution target and the entry pass. */
  gpuBytes(): number;
  dispose(): void;
}

/** One montage on its way to the GPU (Renderer.beginMontage). */
export interface MontageUpload {
  readonly plan: VolumePlan;
  /** Uploads page `index` (decoded with no colour conversion and no premultiplication). */
  page(index: number, bitmap: ImageBitmap): void;
  /** Makes the montage the current volume (every page must have been given). */
  finish(): void;
  /** Frees what was made, leaving the current volume as it was. */
  cancel(): void;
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

/** The GPU side of the current volume: its textures and the brick grid they were built from. */
interface VolumeOnGpu {
  volume: LoadedVolume;
  plan: VolumePlan;
  /** One texture per slab of the plan. */
  codes: WebGLTexture[];
  gradients: WebGLTexture | null;
  bricks: WebGLTexture | null;
  ranges: BrickRanges;
  /** The shader switches and uniforms that say how the volume is held (slabs, gradients): fixed for its life. */
  defines: Defines;
  uniforms: Record<string, UniformValue>;
  /** Tables of the current TF for this volume and step; null when they need building again. */
  tables: TfTables | null;
}

/** The shader switches and uniforms that say how a volume is held (slabs, gradients). */
function volumeShaderInputs(volume: LoadedVolume, plan: VolumePlan): { defines: Defines; uniforms: Record<string, UniformValue> } {
  const { dims, spacing, sixteenBit } = volume;
  const slab = (i: number, key: 'first' | 'count') => plan.slabs[i]?.[key] ?? 1;
  const four = (key: 'first' | 'count'): UniformValue => ({ kind: '4f', value: [slab(0, key), slab(1, key), slab(2, key), slab(3, key)] });
  return {
    defines: { SLABS: plan.slabs.length, GRADIENT_TEXTURE: plan.gradients === 'texture' },
    uniforms: {
      uSlabFirst: four('first'),
      uSlabCount: four('count'),
      uVolumeDims: { kind: '3i', value: dims },
      uVoxelTS: { kind: '3f', value: dims.map((n) => 1 / n) as Vec3 },
      uGradientScale: { kind: '3f', value: spacing.map((mm) => 1 / (2 * mm)) as Vec3 },
      // Less than half a code's difference between the two neighbours counts as no gradient.
      uFlatGradient: { kind: '1f', value: 0.5 / (sixteenBit ? 65535 : 255) / (2 * Math.max(...spacing)) },
    },
  };
}

/** Creates a renderer on a canvas; throws WebGL2UnavailableError when WebGL2 is missing. */
export function createRenderer(canvas: HTMLCanvasElement | OffscreenCanvas): Renderer {
  const gl = canvas.getContext('webgl2', {
    antialias: false,
    premultipliedAlpha: true,
    preserveDrawingBuffer: true,
  }) as WebGL2RenderingContext | null;
  if (!gl) throw new WebGL2UnavailableError();
  const programs = createProgramCache(gl, vertexSource, fragmentSource, MAX_PROGRAMS);
  // The usual variant now, so a shader that does not compile fails here rather than at a frame.
  programs.get(switches(DEFAULT_PARAMS, false, true, true));
  const entryPass = createEntryPass(gl);
  const vao = gl.createVertexArray();
  const preintTexture = createTableTexture(gl, TABLE_SIZE, TABLE_SIZE);
  const postTexture = createTableTexture(gl, TABLE_SIZE, 1);
  // The reduced-resolution target used while the user drags (adaptive quality).
  const lowRes = createSizedTarget(gl, 'colour');
  let slicePass: SlicePass | null = null;
  const stats: FrameStats = { lastMs: 0, frames: 0, program: '' };
  let current: VolumeOnGpu | null = null;
  let notice: string | null = null;
  let tf: TransferFunction = [];
  let params: RenderParams = structuredClone(DEFAULT_PARAMS);
  let camera: CameraState = standardView('anterior');
  let shininessRun: ShininessRun = { value: NaN, frames: 0 };

  /** The TF's tables for the current volume and step, built and uploaded when stale. */
  const tablesOf = (gpu: VolumeOnGpu): TfTables => {
    if (gpu.tables) return gpu.tables;
    const tables = buildTfTables(tf, gpu.volume, params.stepVoxels, gpu.ranges);
    uploadTable(gl, preintTexture, TABLE_SIZE, TABLE_SIZE, tables.preintegrated);
    uploadTable(gl, postTexture, TABLE_SIZE, 1, tables.post);
    gpu.bricks = uploadBricks(gl, gpu.bricks, gpu.ranges.counts, tables.distance);
    entryPass.setFaces(tables.faces);
    return (gpu.tables = tables);
  };

  // A quarter of the memory the browser reports (limits.ts defaultBudget), until setBudget says otherwise.
  let budgetBytes = deviceBudget();
  const deviceLimits = (): GpuLimits => ({
    max3d: textureLimits(gl).max3d,
    budgetBytes,
    maxTextureBytes: DEFAULT_MAX_TEXTURE_BYTES,
    gradients: 'auto',
  });

  /** Frees the current volume's textures. */
  const release = () => {
    if (current) for (const t of [...current.codes, current.gradients, current.bricks]) if (t) gl.deleteTexture(t);
    current = null;
  };
  const adopt = (volume: LoadedVolume, plan: VolumePlan, codes: WebGLTexture[], message: string | null) => {
    release();
    current = {
      volume,
      plan,
      codes,
      gradients: null,
      bricks: null,
      ranges: brickRanges(volume),
      tables: null,
      ...volumeShaderInputs(volume, plan),
    };
    notice = message;
  };

  /**
   * The plan for a volume and its textures. A texture the device refuses is tried again in more,
   * smaller slabs, then at reduced resolution: how the device's real limit is found.
   */
  const allocate = (dims: Vec3, sixteenBit: boolean, limits: GpuLimits): { plan: VolumePlan; textures: WebGLTexture[] } => {
    let tried = limits;
    for (;;) {
      const plan = planVolume(dims, sixteenBit, tried);
      try {
        return { plan, textures: createSlabTextures(gl, plan.dims, plan.slabs, sixteenBit) };
      } catch (err) {
        if (!(err instanceof TextureMemoryError)) throw err;
        const largest = Math.max(...plan.slabs.map((slab) => plan.dims[0] * plan.dims[1] * slab.count)) * (sixteenBit ? 2 : 1);
        if (largest < 4 * 1024 * 1024) throw err;
        tried = { ...tried, maxTextureBytes: largest / 2, budgetBytes: Math.min(tried.budgetBytes, plan.bytes) };
      }
    }
  };

  /** The volume's slab textures, on the units after `first`. */
  const bindVolume = (gpu: VolumeOnGpu, uniforms: Map<string, WebGLUniformLocation>, first: number) => {
    ['uVolume', 'uVolume1', 'uVolume2', 'uVolume3'].forEach((name, i) => {
      gl.activeTexture(gl.TEXTURE0 + first + i);
      gl.bindTexture(gl.TEXTURE_3D, gpu.codes[i] ?? null);
      const location = uniforms.get(name);
      if (location) gl.uniform1i(location, first + i);
    });
  };

  const whole = (): Rect => ({ x: 0, y: 0, width: gl.drawingBufferWidth, height: gl.drawingBufferHeight });
  const draw = (gpu: VolumeOnGpu, scale: number, area: Rect) => {
    const { volume } = gpu;
    const tables = tablesOf(gpu);
    if (params.lighting.enabled && !gpu.gradients && gpu.plan.gradients === 'texture')
      gpu.gradients = uploadGradients(gl, volume.dims, (volume.gradients ??= gradientBytes(volume)));
    const { width, height } = area;
    const plan = planFrame({
      volume,
      params,
      camera,
      canvas: area,
      scale,
      bricks: gpu.bricks ? { size: gpu.ranges.size, counts: gpu.ranges.counts } : null,
      occupied: tables.occupied,
      entryTriangles: entryPass.triangles,
      visible: tables.visible,
      shininessRun,
    });
    shininessRun = plan.shininessRun;
    const { viewport } = plan;
    const target = plan.reduced ? lowRes.at(viewport.width, viewport.height) : null;
    const entryTexture = plan.entryPass ? entryPass.draw(plan.toClip!, plan.extentMm, viewport.width, viewport.height) : null;
    // Straight into its rectangle of the window, or at reduced size offscreen and scaled up.
    const origin = plan.uniforms['uOrigin']!.value as [number, number];
    gl.bindFramebuffer(gl.FRAMEBUFFER, target?.framebuffer ?? null);
    gl.viewport(origin[0], origin[1], viewport.width, viewport.height);
    gl.enable(gl.SCISSOR_TEST);
    gl.scissor(origin[0], origin[1], viewport.width, viewport.height);
    const extra = gpu.defines;
    const program =
      (plan.preferredDefines ? programs.ifReady({ ...plan.preferredDefines, ...extra }) : null) ??
      programs.get({ ...plan.defines, ...extra });
    stats.program = program.key;
    gl.useProgram(program.program);
    gl.bindVertexArray(vao);
    const textures: Array<[string, number, WebGLTexture | null]> = [
      ['uPreint', gl.TEXTURE_2D, preintTexture],
      ['uPost', gl.TEXTURE_2D, postTexture],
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
    bindVolume(gpu, program.uniforms, textures.length);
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
        area.x + width,
        area.y + height,
        gl.COLOR_BUFFER_BIT,
        gl.LINEAR,
      );
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    }
  };

  return {
    gl,
    get params() {
      return params;
    },
    get camera() {
      return camera;
    },
    get volume() {
      return current?.volume ?? null;
    },
    get notice() {
      return notice;
    },
    get plan() {
      return current?.plan ?? null;
    },
    limits: deviceLimits,
    setBudget(bytes) {
      budgetBytes = bytes;
    },
    setVolumeData(data, domain, limits = {}) {
      const sixteenBit = data.codeMax === 65535;
      const { plan, textures } = allocate(data.dims, sixteenBit, { ...deviceLimits(), budgetBytes: Infinity, ...limits });
      if (plan.factor !== 1) throw new Error('a volume given as data must fit the GPU as it is');
      uploadVolumeData(gl, textures, plan.slabs, data);
      const origin = data.origin ?? centredOrigin(data);
      adopt(
        {
          dims: data.dims,
          spacing: data.spacing,
          axes: data.axes,
          origin,
          sixteenBit,
          domain: domain ?? { min: 0, max: 1 },
          codes: data.codes,
        },
        plan,
        textures,
        null,
      );
    },
    restoreVolume(volume, message) {
      const { plan, textures } = allocate(volume.dims, volume.sixteenBit, { ...deviceLimits(), budgetBytes: Infinity });
      uploadVolumeData(gl, textures, plan.slabs, { dims: volume.dims, codes: volume.codes, codeMax: volume.sixteenBit ? 65535 : 255 });
      adopt({ ...volume }, plan, textures, message);
    },
    setMontage(manifest, pages, limits = {}) {
      const upload = this.beginMontage(manifest, limits);
      pages.forEach((bitmap, i) => upload.page(i, bitmap));
      upload.finish();
    },
    beginMontage(manifest, limits = {}) {
      const sixteenBit = manifest.encoding.kind === 'gray16';
      const device = deviceLimits();
      const wanted: GpuLimits = { ...device, ...limits, max3d: Math.min(limits.max3d ?? Infinity, device.max3d) };
      const codeMax = sixteenBit ? 65535 : 255;
      const { slope, intercept } = manifest.value;
      const domain = { min: intercept, max: codeMax * slope + intercept };
      const { axes, origin } = manifest.orientation;
      const { plan, textures } = allocate(manifest.dims, sixteenBit, wanted);
      const voxels = manifest.dims[0] * manifest.dims[1] * manifest.dims[2];
      // A volume held at reduced resolution is box-filtered from all its codes, gathered here.
      const full = plan.factor > 1 ? (sixteenBit ? new Uint16Array(voxels) : new Uint8Array(voxels)) : null;
      const given = new Set<number>();
      let open = true;
      const free = () => {
        if (open) for (const t of textures) gl.deleteTexture(t);
        open = false;
      };
      return {
        plan,
        page(index, bitmap) {
          if (!open) throw new Error('this montage upload is over');
          if (full) decodePageIn2d(manifest, index, bitmap, full);
          else uploadMontagePage(gl, textures, plan.slabs, manifest, index, bitmap);
          given.add(index);
        },
        finish() {
          if (!open) throw new Error('this montage upload is over');
          if (given.size !== manifest.pages.length)
            throw new Error(`${manifest.pages.length - given.size} page(s) of the montage were not given`);
          if (gl.isContextLost()) throw new ContextLostError();
          open = false;
          if (!full) {
            const codes = readVolumeCodes(gl, textures, plan.slabs, manifest.dims, sixteenBit);
            adopt({ dims: manifest.dims, spacing: manifest.spacing, axes, origin, sixteenBit, domain, codes }, plan, textures, null);
            return;
          }
          const small = downsampleCodes(full, manifest.dims, plan.factor);
          uploadVolumeData(gl, textures, plan.slabs, { dims: small.dims, codes: small.codes, codeMax });
          const geometry = coarseGeometry(manifest.dims, manifest.spacing, origin, axes, small.dims);
          adopt(
            { dims: small.dims, spacing: geometry.spacing, axes, origin: geometry.origin, sixteenBit, domain, codes: small.codes },
            plan,
            textures,
            `Shown at reduced resolution (${small.dims.join('×')} of ${manifest.dims.join('×')} voxels): ${plan.reason}.`,
          );
        },
        cancel: free,
      };
    },
    setTransferFunction(next) {
      tf = next;
      if (current) current.tables = null;
    },
    setParams(next) {
      if (next.stepVoxels !== undefined && !(next.stepVoxels > 0)) throw new Error('stepVoxels must be positive');
      if (next.stepVoxels !== undefined && next.stepVoxels !== params.stepVoxels && current) current.tables = null;
      params = { ...params, ...next, lighting: { ...params.lighting, ...next.lighting }, clip: { ...params.clip, ...next.clip } };
    },
    setCamera(next) {
      camera = next;
    },
    gradients() {
      if (!current) throw new Error('no volume');
      return (current.volume.gradients ??= gradientBytes(current.volume));
    },
    occupiedBox() {
      return current ? tablesOf(current).occupied : null;
    },
    tables() {
      if (!current)
        return {
          tf: new Float32Array(TABLE_SIZE * 4),
          preintegrated: new Float32Array(TABLE_SIZE * TABLE_SIZE * 4),
          post: new Float32Array(TABLE_SIZE * 4),
        };
      const { tf: table, preintegrated, post } = tablesOf(current);
      return { tf: table, preintegrated, post };
    },
    render(options = {}) {
      if (!current || gl.isContextLost()) return;
      const started = performance.now();
      draw(current, options.scale ?? 1, options.rect ?? whole());
      stats.lastMs = performance.now() - started;
      stats.frames++;
    },
    renderSlice(slice, rect) {
      if (!current || gl.isContextLost()) return;
      slicePass ??= createSlicePass(gl);
      const plan = planSlice(current.volume, slice, rect);
      const gpu = current;
      slicePass.draw(
        (uniforms, first) => (bindVolume(gpu, uniforms, first), applyUniforms(gl, uniforms, gpu.uniforms)),
        { ...plan.defines, SLABS: gpu.defines['SLABS']! },
        plan.uniforms,
        rect,
        plan.rect,
      );
    },
    readPixels(rect = whole()) {
      const out = new Uint8Array(rect.width * rect.height * 4);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.readPixels(rect.x, rect.y, rect.width, rect.height, gl.RGBA, gl.UNSIGNED_BYTE, out);
      return out;
    },
    stats: () => ({ ...stats }),
    gpuBytes() {
      const volume = current?.volume;
      const voxels = volume ? volume.dims[0] * volume.dims[1] * volume.dims[2] : 0;
      const bricks = current?.bricks ? current.ranges.counts[0] * current.ranges.counts[1] * current.ranges.counts[2] : 0;
      const slabVoxels = current ? current.plan.slabs.reduce((n, slab) => n + volume!.dims[0] * volume!.dims[1] * slab.count, 0) : 0;
      return (
        slabVoxels * (volume?.sixteenBit ? 2 : 1) +
        (current?.gradients ? voxels * 4 : 0) +
        TABLE_SIZE * (TABLE_SIZE + 1) * tableFormat(gl).bytesPerTexel +
        bricks +
        lowRes.bytes() +
        entryPass.bytes()
      );
    },
    dispose() {
      release();
      for (const t of [preintTexture, postTexture]) gl.deleteTexture(t);
      lowRes.dispose();
      slicePass?.dispose();
      programs.dispose();
      entryPass.dispose();
      gl.deleteVertexArray(vao);
    },
  };
}
