import { mat4 } from 'gl-matrix';
import { brickRanges, emptyDistance, occupancy, occupiedBox, occupiedFaces, type BrickRanges } from './occupancy';
import { boxInDepthRange, clipToObject, extentMm, radiusMm, screenBounds, standardView, type CameraState, type VolumeGeometry } from './camera';
import { postClassTable, preintegrationTable } from './preintegration';
import { DEFAULT_PARAMS, settleShininess, stepMm, type RenderParams, type ShininessRun } from './render-params';
import { sampleTable, TABLE_SIZE, type TransferFunction, type ValueDomain } from './transfer-function';
import type { VolumeData } from './volume-data';
import { locateSlice, type MontageManifest, type Vec3 } from '../../../contracts/montage';
import { downsampleCodes, downsampleFactor, DEFAULT_BUDGET_BYTES } from './limits';
import { finishProgram, programReady, startProgram, uniformLocations, withDefines, type Defines, type StartedProgram } from './gl/program';
import { createTableTexture, createVolumeTexture, tableFormat, readVolumeCodes, uploadBricks, uploadGradients, uploadMontagePages, uploadTable, uploadVolumeData } from './gl/textures';
import { createEntryPass } from './gl/entry-pass';
import { createSizedTarget } from './gl/sized-target';
import { gradientBytes } from './gradients';
import vertexSource from './gl/raycast.vert.glsl?raw';
import fragmentSource from './gl/raycast.frag.glsl?raw';

/** A volume as the renderer holds it: geometry, how codes map to physical values, and the codes. */
export interface LoadedVolume extends VolumeGeometry {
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
  /** Tables of the current TF and step (what the CPU reference needs too). */
  tables(): { tf: Float32Array; preintegrated: Float32Array; post: Float32Array };
  /** Draws a frame; with `scale` < 1 at that fraction of the resolution and twice the step (while dragging). */
  render(options?: { scale?: number }): void;
  /** The last frame's pixels (RGBA, rows bottom-up). */
  readPixels(): Uint8Array;
  stats(): FrameStats;
  /** Bytes of GPU memory held now: volume, gradients, tables, brick grid, the reduced-resolution target and the entry pass. */
  gpuBytes(): number;
  dispose(): void;
}

/** Largest 3D texture side and a default texture memory budget. */
export function textureLimits(gl: WebGL2RenderingContext): { max3d: number } {
  return { max3d: gl.getParameter(gl.MAX_3D_TEXTURE_SIZE) as number };
}

/**
 * The codes of decoded pages, read through a 2D canvas (for volumes too large to upload whole;
 * the bitmaps were decoded without colour conversion, and PNG pages carry no colour profile).
 */
function decodePagesIn2d(manifest: MontageManifest, pages: ImageBitmap[]): Uint8Array | Uint16Array {
  const [nx, ny, nz] = manifest.dims;
  const sixteen = manifest.encoding.kind === 'gray16';
  const codes = sixteen ? new Uint16Array(nx * ny * nz) : new Uint8Array(nx * ny * nz);
  const pixels = pages.map((bitmap) => {
    const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
    const context = canvas.getContext('2d', { willReadFrequently: true });
    if (!context) throw new Error('no 2D canvas to decode the pages');
    context.drawImage(bitmap, 0, 0);
    return context.getImageData(0, 0, bitmap.width, bitmap.height).data;
  });
  for (let z = 0; z < nz; z++) {
    const { page, x: x0, y: y0 } = locateSlice(manifest, z);
    const data = pixels[page]!;
    const width = pages[page]!.width;
    for (let y = 0; y < ny; y++)
      for (let x = 0; x < nx; x++) {
        const o = ((y0 + y) * width + x0 + x) * 4;
        codes[x + nx * (y + ny * z)] = sixteen ? (data[o]! << 8) | data[o + 1]! : data[o]!;
      }
  }
  return codes;
}

/** This browser (or its settings) gives no WebGL2 context. */
export class WebGL2UnavailableError extends Error {
  override name = 'WebGL2UnavailableError';
  constructor() {
    super('WebGL2 is not available in this browser');
  }
}

/** Creates a renderer on a canvas; throws WebGL2UnavailableError when WebGL2 is missing. */
export function createRenderer(canvas: HTMLCanvasElement | OffscreenCanvas): Renderer {
  const gl = canvas.getContext('webgl2', { antialias: false, premultipliedAlpha: true, preserveDrawingBuffer: true }) as WebGL2RenderingContext | null;
  if (!gl) throw new WebGL2UnavailableError();
  // One program per combination of the shader's compile-time switches, compiled when first used
  // (the map's order is the order of last use).
  const programs = new Map<string, { program: WebGLProgram; uniforms: Map<string, WebGLUniformLocation> }>();
  // Variants that only make a frame faster compile in the background where the browser can
  // (KHR_parallel_shader_compile); until one is ready, frames use the general one.
  const pending = new Map<string, StartedProgram | 'failed'>();
  const keyOf = (defines: Defines) => Object.entries(defines).map(([name, value]) => `${name}=${String(value)}`).join(' ');
  const optionalVariant = (defines: Defines) => {
    const key = keyOf(defines);
    if (programs.has(key)) return variant(defines);
    const started = pending.get(key) ?? startProgram(gl, vertexSource, withDefines(fragmentSource, defines));
    pending.set(key, started);
    if (started === 'failed' || !programReady(gl, started)) return null;
    try {
      const program = finishProgram(gl, started);
      programs.set(key, { program, uniforms: uniformLocations(gl, program) });
      pending.delete(key);
      return variant(defines);
    } catch {
      // The general variant still draws the same picture; do not try this one again.
      pending.set(key, 'failed');
      return null;
    }
  };
  const variant = (defines: Defines) => {
    const key = keyOf(defines);
    let found = programs.get(key);
    if (found) programs.delete(key);
    else {
      const program = finishProgram(gl, startProgram(gl, vertexSource, withDefines(fragmentSource, defines)));
      found = { program, uniforms: uniformLocations(gl, program) };
    }
    programs.set(key, found);
    for (const [old, { program }] of programs) {
      if (programs.size <= MAX_PROGRAMS) break;
      gl.deleteProgram(program);
      programs.delete(old);
    }
    return { ...found, key };
  };
  /** `shininess`: a whole exponent to compile in, or 0 for pow with the uniform. */
  const switches = (p: RenderParams, sixteenBit: boolean, skipping: boolean, entry: boolean, shininess = 0): Defines => {
    const mode = ['composite', 'mip', 'minip', 'average'].indexOf(p.mode);
    if (mode !== 0) return { MODE: mode, SIXTEEN_BIT: sixteenBit };
    const lighting: Defines = p.lighting.enabled ? { LIGHTING: true, SHININESS: shininess } : { LIGHTING: false };
    return { MODE: 0, SIXTEEN_BIT: sixteenBit, PREINTEGRATED: p.classification === 'preintegrated', ...lighting, SKIPPING: skipping, ENTRY: entry };
  };
  // The usual variant now, so a shader that does not compile fails here rather than at a frame.
  let uniforms = variant(switches(DEFAULT_PARAMS, false, true, true)).uniforms;
  let shininessRun: ShininessRun = { value: NaN, frames: 0 };
  const entryPass = createEntryPass(gl);
  const vao = gl.createVertexArray();
  const preintTexture = createTableTexture(gl, TABLE_SIZE, TABLE_SIZE);
  const postTexture = createTableTexture(gl, TABLE_SIZE, 1);
  let volumeTexture: WebGLTexture | null = null;
  let brickTexture: WebGLTexture | null = null;
  let gradientTexture: WebGLTexture | null = null;
  let volume: LoadedVolume | null = null;
  let notice: string | null = null;
  let ranges: BrickRanges | null = null;
  let tf: TransferFunction = [];
  let params: RenderParams = structuredClone(DEFAULT_PARAMS);
  let camera: CameraState = standardView('anterior');
  let tfTable: Float32Array = new Float32Array(TABLE_SIZE * 4);
  let preint: Float32Array = new Float32Array(TABLE_SIZE * TABLE_SIZE * 4);
  let post: Float32Array = new Float32Array(TABLE_SIZE * 4);
  let tablesDirty = true;
  /** Normalised values outside which the TF has no opacity (one entry of margin for filtering). */
  let visible: [number, number] = [0, 1];
  const stats: FrameStats = { lastMs: 0, frames: 0, program: '' };
  // The reduced-resolution target used while the user drags (adaptive quality).
  const lowRes = createSizedTarget(gl, 'colour');

  // Texture-space box around the bricks that can show something under the current TF (null: none).
  let occupied: ReturnType<typeof occupiedBox> = { min: [0, 0, 0], max: [1, 1, 1] };
  const rebuildTables = () => {
    if (!volume) return;
    tfTable = sampleTable(tf, volume.domain);
    const d = params.stepVoxels;
    preint = preintegrationTable(tfTable, d);
    post = postClassTable(tfTable, d);
    let first = -1;
    let last = -1;
    for (let i = 0; i < TABLE_SIZE; i++) {
      if (tfTable[4 * i + 3]! > 0) {
        if (first < 0) first = i;
        last = i;
      }
    }
    visible = first < 0 ? [2, -1] : [Math.max(0, first - 1) / (TABLE_SIZE - 1), Math.min(TABLE_SIZE - 1, last + 1) / (TABLE_SIZE - 1)];
    uploadTable(gl, preintTexture, TABLE_SIZE, TABLE_SIZE, preint);
    uploadTable(gl, postTexture, TABLE_SIZE, 1, post);
    if (ranges) {
      const flags = occupancy(ranges, tfTable, volume.sixteenBit ? 65535 : 255);
      brickTexture = uploadBricks(gl, brickTexture, ranges.counts, emptyDistance(flags, ranges.counts));
      occupied = occupiedBox(flags, ranges.counts, volume.dims, ranges.size);
      // (Too many faces to be worth rasterising: rays start at the occupied box instead.)
      entryPass.setFaces(occupiedFaces(flags, ranges.counts, volume.dims, ranges.size) ?? new Float32Array(0));
    }
    tablesDirty = false;
  };

  const adopt = (loaded: LoadedVolume) => {
    if (gradientTexture) gl.deleteTexture(gradientTexture);
    gradientTexture = null;
    volume = loaded;
    ranges = brickRanges(loaded);
    tablesDirty = true;
  };

  const set = (name: string, apply: (location: WebGLUniformLocation) => void) => {
    const location = uniforms.get(name);
    if (location) apply(location);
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
      return volume;
    },
    get notice() {
      return notice;
    },
    setVolumeData(data, domain) {
      if (volumeTexture) gl.deleteTexture(volumeTexture);
      const sixteenBit = data.codeMax === 65535;
      volumeTexture = createVolumeTexture(gl, data.dims, sixteenBit);
      uploadVolumeData(gl, volumeTexture, data);
      adopt({ dims: data.dims, spacing: data.spacing, axes: data.axes, sixteenBit, domain: domain ?? { min: 0, max: 1 }, codes: data.codes });
    },
    setMontage(manifest, pages, limits = {}) {
      const sixteenBit = manifest.encoding.kind === 'gray16';
      const max3d = Math.min(limits.max3d ?? Infinity, textureLimits(gl).max3d);
      const factor = downsampleFactor(manifest.dims, sixteenBit, max3d, limits.budgetBytes ?? DEFAULT_BUDGET_BYTES);
      const codeMax = sixteenBit ? 65535 : 255;
      const { slope, intercept } = manifest.value;
      const domain = { min: intercept, max: codeMax * slope + intercept };
      if (volumeTexture) gl.deleteTexture(volumeTexture);
      if (factor > 1) {
        const small = downsampleCodes(decodePagesIn2d(manifest, pages), manifest.dims, factor);
        const spacing = manifest.spacing.map((s) => s * factor) as [number, number, number];
        volumeTexture = createVolumeTexture(gl, small.dims, sixteenBit);
        uploadVolumeData(gl, volumeTexture, { dims: small.dims, spacing, axes: manifest.orientation.axes, codes: small.codes, codeMax });
        adopt({ dims: small.dims, spacing, axes: manifest.orientation.axes, sixteenBit, domain, codes: small.codes });
        notice = `Shown at reduced resolution (${small.dims.join('×')} of ${manifest.dims.join('×')} voxels): the full volume does not fit this device's graphics memory or 3D texture size (${max3d}).`;
        return;
      }
      notice = null;
      volumeTexture = createVolumeTexture(gl, manifest.dims, sixteenBit);
      uploadMontagePages(gl, volumeTexture, manifest, pages);
      const codes = readVolumeCodes(gl, volumeTexture, manifest.dims, sixteenBit);
      adopt({ dims: manifest.dims, spacing: manifest.spacing, axes: manifest.orientation.axes, sixteenBit, domain, codes });
    },
    setTransferFunction(next) {
      tf = next;
      tablesDirty = true;
    },
    setParams(next) {
      if (next.stepVoxels !== undefined && !(next.stepVoxels > 0)) throw new Error('stepVoxels must be positive');
      if (next.stepVoxels !== undefined && next.stepVoxels !== params.stepVoxels) tablesDirty = true;
      params = { ...params, ...next, lighting: { ...params.lighting, ...next.lighting }, clip: { ...params.clip, ...next.clip } };
    },
    setCamera(next) {
      camera = next;
    },
    gradients() {
      if (!volume) throw new Error('no volume');
      return (volume.gradients ??= gradientBytes(volume));
    },
    tables() {
      if (tablesDirty) rebuildTables();
      return { tf: tfTable, preintegrated: preint, post };
    },
    render(options = {}) {
      if (!volume || !volumeTexture || gl.isContextLost()) return;
      const started = performance.now();
      if (tablesDirty) rebuildTables();
      if (params.lighting.enabled && !gradientTexture) {
        volume.gradients ??= gradientBytes(volume);
        gradientTexture = uploadGradients(gl, volume.dims, volume.gradients);
      }
      const width = gl.drawingBufferWidth;
      const height = gl.drawingBufferHeight;
      const scale = Math.min(1, options.scale ?? 1);
      const lowSize = { width: Math.max(1, Math.round(width * scale)), height: Math.max(1, Math.round(height * scale)) };
      const target = scale < 1 ? { ...lowSize, ...lowRes.at(lowSize.width, lowSize.height) } : null;
      const skipping = Boolean(params.emptySpaceSkipping && brickTexture);
      const extent = extentMm(volume);
      const p = params;
      const step = stepMm(p, volume.spacing) * (scale < 1 ? 2 : 1);
      const toObject = clipToObject(camera, volume!, width / height);
      const toClip = mat4.invert(mat4.create(), toObject);
      // Only the pixels whose rays can meet the clip box (and, in composite with skipping, the
      // occupied box) run the shader; the rest stay cleared, which is what those rays would give.
      const useOccupied = skipping && p.mode === 'composite';
      const lo = [0, 1, 2].map((i) => Math.max(p.clip.min[i]!, useOccupied ? (occupied?.min[i] ?? 1) : 0) * extent[i]!) as Vec3;
      const hi = [0, 1, 2].map((i) => Math.min(p.clip.max[i]!, useOccupied ? (occupied?.max[i] ?? 0) : 1) * extent[i]!) as Vec3;
      const empty = lo.some((v, i) => v >= hi[i]!);
      const viewport = target ?? { width, height };
      // Rays start at the nearest occupied brick, found by rasterising the occupied bricks' faces,
      // when every face lies between the near and far planes (none is cut off: the whole occupied
      // box, since a brick the clip box cuts is drawn whole).
      const facesInRange = (box: NonNullable<typeof occupied>) => boxInDepthRange(toClip!, box.min.map((v, i) => v * extent[i]!) as Vec3, box.max.map((v, i) => v * extent[i]!) as Vec3);
      const useEntry = Boolean(useOccupied && !empty && toClip && occupied && entryPass.triangles > 0 && facesInRange(occupied));
      const entryTexture = useEntry ? entryPass.draw(toClip!, extent, viewport.width, viewport.height) : null;
      gl.bindFramebuffer(gl.FRAMEBUFFER, target?.framebuffer ?? null);
      gl.viewport(0, 0, viewport.width, viewport.height);
      const settled = settleShininess(shininessRun, p.lighting.shininess, scale === 1);
      shininessRun = settled.run;
      const whole = settled.whole;
      const current = (whole ? optionalVariant(switches(params, volume.sixteenBit, skipping, useEntry, whole)) : null) ?? variant(switches(params, volume.sixteenBit, skipping, useEntry));
      stats.program = current.key;
      uniforms = current.uniforms;
      gl.useProgram(current.program);
      gl.bindVertexArray(vao);
      const textures: Array<[string, number, WebGLTexture | null]> = [
        ['uVolume', gl.TEXTURE_3D, volumeTexture],
        ['uPreint', gl.TEXTURE_2D, preintTexture],
        ['uPost', gl.TEXTURE_2D, postTexture],
        ['uBricks', gl.TEXTURE_3D, brickTexture],
        ['uGradients', gl.TEXTURE_3D, gradientTexture],
        ['uEntry', gl.TEXTURE_2D, entryTexture],
      ];
      textures.forEach(([name, target, texture], unit) => {
        gl.activeTexture(gl.TEXTURE0 + unit);
        gl.bindTexture(target, texture);
        set(name, (l) => gl.uniform1i(l, unit));
      });
      set('uClipToObject', (l) => gl.uniformMatrix4fv(l, false, toObject as Float32Array));
      set('uExtentOS', (l) => gl.uniform3fv(l, extent));
      set('uClipMin', (l) => gl.uniform3fv(l, p.clip.min));
      set('uClipMax', (l) => gl.uniform3fv(l, p.clip.max));
      set('uPlaneOn', (l) => gl.uniform1i(l, p.clip.plane ? 1 : 0));
      const plane = p.clip.plane;
      set('uPlaneTS', (l) => (plane ? gl.uniform4f(l, plane.normal[0], plane.normal[1], plane.normal[2], plane.distance) : gl.uniform4f(l, 0, 0, 0, 0)));
      set('uStepMm', (l) => gl.uniform1f(l, step));
      set('uMaxSteps', (l) => gl.uniform1i(l, Math.ceil((2 * radiusMm(volume!)) / step) + 2));
      set('uJitter', (l) => gl.uniform1i(l, p.jitter ? 1 : 0));
      set('uLight', (l) => gl.uniform4f(l, p.lighting.ambient, p.lighting.diffuse, p.lighting.specular, p.lighting.shininess));
      set('uEarlyTermination', (l) => gl.uniform1f(l, p.earlyTermination));
      set('uWindow', (l) => gl.uniform2f(l, p.window[0], p.window[1]));
      const brick = ranges ?? { size: 1, counts: [1, 1, 1] };
      set('uBrickMm', (l) => gl.uniform3fv(l, volume!.spacing.map((s) => s * brick.size)));
      set('uBrickScale', (l) => gl.uniform3fv(l, volume!.dims.map((n, i) => n / (brick.size * brick.counts[i]!))));
      set('uTableSize', (l) => gl.uniform1f(l, TABLE_SIZE));
      set('uVisible', (l) => gl.uniform2f(l, visible[0], visible[1]));
      set('uOccupiedMin', (l) => gl.uniform3fv(l, skipping ? (occupied?.min ?? [1, 1, 1]) : [0, 0, 0]));
      set('uOccupiedMax', (l) => gl.uniform3fv(l, skipping ? (occupied?.max ?? [0, 0, 0]) : [1, 1, 1]));
      set('uEntryMarginMm', (l) => gl.uniform1f(l, 0.25 * Math.min(...volume!.spacing)));
      gl.clearColor(0, 0, 0, 0);
      gl.clear(gl.COLOR_BUFFER_BIT);
      const rect = toClip ? screenBounds(toClip, lo, hi, 4 / Math.min(viewport.width, viewport.height)) : [-1, -1, 1, 1];
      set('uRect', (l) => gl.uniform4fv(l, rect));
      set('uViewport', (l) => gl.uniform2f(l, viewport.width, viewport.height));
      if (!empty) gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
      if (target) {
        gl.bindFramebuffer(gl.READ_FRAMEBUFFER, target.framebuffer);
        gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
        gl.blitFramebuffer(0, 0, target.width, target.height, 0, 0, width, height, gl.COLOR_BUFFER_BIT, gl.LINEAR);
        gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      }
      stats.lastMs = performance.now() - started;
      stats.frames++;
    },
    readPixels() {
      const out = new Uint8Array(gl.drawingBufferWidth * gl.drawingBufferHeight * 4);
      gl.readPixels(0, 0, gl.drawingBufferWidth, gl.drawingBufferHeight, gl.RGBA, gl.UNSIGNED_BYTE, out);
      return out;
    },
    stats: () => ({ ...stats }),
    gpuBytes() {
      const voxels = volume ? volume.dims[0] * volume.dims[1] * volume.dims[2] : 0;
      const bricks = ranges && brickTexture ? ranges.counts[0] * ranges.counts[1] * ranges.counts[2] : 0;
      return (
        (volumeTexture ? voxels * (volume!.sixteenBit ? 2 : 1) : 0) +
        (gradientTexture ? voxels * 4 : 0) +
        TABLE_SIZE * (TABLE_SIZE + 1) * tableFormat(gl).bytesPerTexel +
        bricks +
        lowRes.bytes() +
        entryPass.bytes()
      );
    },
    dispose() {
      for (const t of [volumeTexture, brickTexture, gradientTexture, preintTexture, postTexture]) if (t) gl.deleteTexture(t);
      lowRes.dispose();
      for (const { program } of programs.values()) gl.deleteProgram(program);
      for (const started of pending.values()) if (started !== 'failed') gl.deleteProgram(started.program);
      entryPass.dispose();
      gl.deleteVertexArray(vao);
    },
  };
}
