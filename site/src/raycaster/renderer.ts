import type { MontageManifest, Vec3 } from '../../../contracts/montage';
import { brickRanges, type BrickRanges } from './occupancy';
import { standardView, type CameraState } from './camera';
import { decodePagesIn2d } from './dom/decode-pages';
import { planFrame, switches, type Box } from './frame-plan';
import { DEFAULT_PARAMS, type RenderParams, type ShininessRun } from './render-params';
import { buildTfTables, type TfTables } from './tf-tables';
import { TABLE_SIZE, type TransferFunction, type ValueDomain } from './transfer-function';
import type { VolumeData } from './volume-data';
import { downsampleCodes, downsampleFactor, DEFAULT_BUDGET_BYTES } from './limits';
import { createProgramCache } from './gl/program-cache';
import { createTableTexture, createVolumeTexture, tableFormat, readVolumeCodes, uploadBricks, uploadGradients, uploadMontagePages, uploadTable, uploadVolumeData } from './gl/textures';
import { createEntryPass } from './gl/entry-pass';
import { createSizedTarget } from './gl/sized-target';
import { createSlicePass, type SlicePass } from './gl/slice-pass';
import { centredOrigin, type PatientGeometry } from './slice-geometry';
import { planSlice, type Rect, type SliceDraw } from './slice-plan';
import { applyUniforms } from './gl/uniforms';
import { gradientBytes } from './gradients';
import vertexSource from './gl/raycast.vert.glsl?raw';
import fragmentSource from './gl/raycast.frag.glsl?raw';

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
  setVolumeData(volume: VolumeData, domain?: ValueDomain): void;
  /**
   * Decoded montage pages, uploaded without touching voxels in JavaScript. A volume too large for
   * this GPU's 3D textures or the memory budget is downsampled instead, and `notice` says so.
   */
  setMontage(manifest: MontageManifest, pages: ImageBitmap[], limits?: { max3d?: number; budgetBytes?: number }): void;
  /** A message for the user about the current volume (downsampled to fit), or null. */
  readonly notice: string | null;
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

/** Largest 3D texture side and a default texture memory budget. */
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
  codes: WebGLTexture;
  gradients: WebGLTexture | null;
  bricks: WebGLTexture | null;
  ranges: BrickRanges;
  /** Tables of the current TF for this volume and step; null when they need building again. */
  tables: TfTables | null;
}

/** Creates a renderer on a canvas; throws WebGL2UnavailableError when WebGL2 is missing. */
export function createRenderer(canvas: HTMLCanvasElement | OffscreenCanvas): Renderer {
  const gl = canvas.getContext('webgl2', { antialias: false, premultipliedAlpha: true, preserveDrawingBuffer: true }) as WebGL2RenderingContext | null;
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

  /** Frees the current volume's textures (before the next one is made, so both are never held at once). */
  const release = () => {
    if (current) for (const t of [current.codes, current.gradients, current.bricks]) if (t) gl.deleteTexture(t);
    current = null;
  };
  const adopt = (volume: LoadedVolume, codes: WebGLTexture) => {
    current = { volume, codes, gradients: null, bricks: null, ranges: brickRanges(volume), tables: null };
  };

  const whole = (): Rect => ({ x: 0, y: 0, width: gl.drawingBufferWidth, height: gl.drawingBufferHeight });
  const draw = (gpu: VolumeOnGpu, scale: number, area: Rect) => {
    const { volume } = gpu;
    const tables = tablesOf(gpu);
    if (params.lighting.enabled && !gpu.gradients) gpu.gradients = uploadGradients(gl, volume.dims, (volume.gradients ??= gradientBytes(volume)));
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
    const program = (plan.preferredDefines ? programs.ifReady(plan.preferredDefines) : null) ?? programs.get(plan.defines);
    stats.program = program.key;
    gl.useProgram(program.program);
    gl.bindVertexArray(vao);
    const textures: Array<[string, number, WebGLTexture | null]> = [
      ['uVolume', gl.TEXTURE_3D, gpu.codes],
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
    applyUniforms(gl, program.uniforms, plan.uniforms);
    gl.clearColor(0, 0, 0, 0);
    gl.clear(gl.COLOR_BUFFER_BIT);
    gl.disable(gl.SCISSOR_TEST);
    if (!plan.empty) gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
    if (target) {
      gl.bindFramebuffer(gl.READ_FRAMEBUFFER, target.framebuffer);
      gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
      gl.blitFramebuffer(0, 0, viewport.width, viewport.height, area.x, area.y, area.x + width, area.y + height, gl.COLOR_BUFFER_BIT, gl.LINEAR);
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
    setVolumeData(data, domain) {
      release();
      const sixteenBit = data.codeMax === 65535;
      const codes = createVolumeTexture(gl, data.dims, sixteenBit);
      uploadVolumeData(gl, codes, data);
      const origin = data.origin ?? centredOrigin(data);
      adopt({ dims: data.dims, spacing: data.spacing, axes: data.axes, origin, sixteenBit, domain: domain ?? { min: 0, max: 1 }, codes: data.codes }, codes);
    },
    setMontage(manifest, pages, limits = {}) {
      const sixteenBit = manifest.encoding.kind === 'gray16';
      const max3d = Math.min(limits.max3d ?? Infinity, textureLimits(gl).max3d);
      const factor = downsampleFactor(manifest.dims, sixteenBit, max3d, limits.budgetBytes ?? DEFAULT_BUDGET_BYTES);
      const codeMax = sixteenBit ? 65535 : 255;
      const { slope, intercept } = manifest.value;
      const domain = { min: intercept, max: codeMax * slope + intercept };
      const axes = manifest.orientation.axes;
      const origin = manifest.orientation.origin;
      release();
      if (factor > 1) {
        const small = downsampleCodes(decodePagesIn2d(manifest, pages), manifest.dims, factor);
        const spacing = manifest.spacing.map((s) => s * factor) as [number, number, number];
        const codes = createVolumeTexture(gl, small.dims, sixteenBit);
        uploadVolumeData(gl, codes, { dims: small.dims, spacing, axes, codes: small.codes, codeMax });
        // A coarse voxel's centre is the centre of the fine ones it averages.
        const shift = (factor - 1) / 2;
        const coarseOrigin = [0, 1, 2].map((i) => origin[i]! + [0, 1, 2].reduce((sum, a) => sum + axes[a]![i]! * manifest.spacing[a]! * shift, 0)) as Vec3;
        adopt({ dims: small.dims, spacing, axes, origin: coarseOrigin, sixteenBit, domain, codes: small.codes }, codes);
        notice = `Shown at reduced resolution (${small.dims.join('×')} of ${manifest.dims.join('×')} voxels): the full volume does not fit this device's graphics memory or 3D texture size (${max3d}).`;
        return;
      }
      notice = null;
      const codes = createVolumeTexture(gl, manifest.dims, sixteenBit);
      uploadMontagePages(gl, codes, manifest, pages);
      adopt({ dims: manifest.dims, spacing: manifest.spacing, axes, origin, sixteenBit, domain, codes: readVolumeCodes(gl, codes, manifest.dims, sixteenBit) }, codes);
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
      if (!current) return { tf: new Float32Array(TABLE_SIZE * 4), preintegrated: new Float32Array(TABLE_SIZE * TABLE_SIZE * 4), post: new Float32Array(TABLE_SIZE * 4) };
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
      slicePass.draw(current.codes, plan.defines, plan.uniforms, rect, plan.rect);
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
      return (
        voxels * (volume?.sixteenBit ? 2 : 1) +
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
