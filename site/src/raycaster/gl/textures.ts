import { planVolume, type GpuLimits, type Slab, type VolumePlan } from '../limits';
import { ContextLostError } from './program';
import type { DecodedPage } from '../page-decode';
import type { CodeReader, VolumeData } from '../volume-data';

/** The device refused a texture's memory (OUT_OF_MEMORY): try smaller or fewer. */
export class TextureMemoryError extends Error {
  override name = 'TextureMemoryError';
}

/**
 * Creates one volume texture (a slab of `depth` slices): R8 for 8-bit codes, RG8 (low, high byte)
 * for 16-bit ones; trilinear. Asks whether the memory was granted, which is how a device's real
 * limit shows (WebGL reports no memory figure): TextureMemoryError when it was not. With `wait`
 * false it does not ask (the caller reads gl.getError later: requestVolume).
 */
export function createVolumeTexture(
  gl: WebGL2RenderingContext,
  dims: [number, number, number],
  sixteenBit: boolean,
  wait = true,
): WebGLTexture {
  if (wait) clearErrors(gl);
  const texture = gl.createTexture();
  if (!texture || gl.isContextLost()) throw new ContextLostError();
  gl.bindTexture(gl.TEXTURE_3D, texture);
  gl.texStorage3D(gl.TEXTURE_3D, 1, sixteenBit ? gl.RG8 : gl.R8, dims[0], dims[1], dims[2]);
  if (wait) refusal(gl, [texture], dims);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  for (const wrap of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) gl.texParameteri(gl.TEXTURE_3D, wrap, gl.CLAMP_TO_EDGE);
  return texture;
}

/** Clears errors an earlier call left, so the next getError answers for what follows. */
function clearErrors(gl: WebGL2RenderingContext): void {
  while (gl.getError() !== gl.NO_ERROR && !gl.isContextLost());
}

/** Reads the device's answer to the textures just asked for: when it refused them, frees them and throws. */
function refusal(gl: WebGL2RenderingContext, textures: WebGLTexture[], dims: [number, number, number]): void {
  const error = gl.getError();
  if (error === gl.NO_ERROR) return;
  for (const t of textures) gl.deleteTexture(t);
  if (gl.isContextLost() || error === gl.CONTEXT_LOST_WEBGL) throw new ContextLostError();
  throw new TextureMemoryError(`the device refused a ${dims.join('×')} volume texture`);
}

/**
 * A volume's slab textures, one per slab of the plan; all freed if any is refused. With `wait`
 * false the device's answer is not asked for (requestVolume reads it later).
 */
export function createSlabTextures(
  gl: WebGL2RenderingContext,
  dims: [number, number, number],
  slabs: Slab[],
  sixteenBit: boolean,
  wait = true,
): WebGLTexture[] {
  const made: WebGLTexture[] = [];
  try {
    for (const slab of slabs) made.push(createVolumeTexture(gl, [dims[0], dims[1], slab.count], sixteenBit, wait));
    return made;
  } catch (err) {
    for (const t of made) gl.deleteTexture(t);
    throw err;
  }
}

/** Uploads codes held in JavaScript (synthetic or downsampled volumes) into their slabs. */
export function uploadVolumeData(
  gl: WebGL2RenderingContext,
  textures: WebGLTexture[],
  slabs: Slab[],
  volume: Pick<VolumeData, 'dims' | 'codes' | 'codeMax'>,
): void {
  uploadCodes(gl, textures, slabs, volume.dims, volume.codeMax !== 255, { firstSlice: 0, sliceCount: volume.dims[2], codes: volume.codes });
}

/**
 * Uploads slices of codes (a decoded page's, or a whole volume's) into the slabs that hold them,
 * one texSubImage3D a slab, with no per-voxel JavaScript: 16-bit codes go up as their own bytes,
 * little-endian, so the RG8 texel holds the low byte in R and the high one in G (volume.glsl's
 * CODE_OF_BYTES; every browser's platform is little-endian). A slice on a slab border goes into
 * both slabs.
 */
export function uploadCodes(
  gl: WebGL2RenderingContext,
  textures: WebGLTexture[],
  slabs: Slab[],
  dims: [number, number, number],
  sixteenBit: boolean,
  page: Pick<DecodedPage, 'firstSlice' | 'sliceCount' | 'codes'>,
): void {
  const [nx, ny] = dims;
  const plane = nx * ny;
  const { codes } = page;
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  slabs.forEach((slab, i) => {
    const from = Math.max(slab.first, page.firstSlice);
    const to = Math.min(slab.first + slab.count, page.firstSlice + page.sliceCount);
    if (from >= to) return;
    const slices = codes.subarray((from - page.firstSlice) * plane, (to - page.firstSlice) * plane);
    const bytes = new Uint8Array(slices.buffer, slices.byteOffset, slices.byteLength);
    gl.bindTexture(gl.TEXTURE_3D, textures[i]!);
    gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, from - slab.first, nx, ny, to - from, sixteenBit ? gl.RG : gl.RED, gl.UNSIGNED_BYTE, bytes);
  });
}

/**
 * A volume's codes read back from its textures on demand: a box of voxels (`from` to `to`,
 * inclusive), a slice at a time, each from the first slab that holds it. The volume's codes are
 * held once, in its textures: the readouts, region statistics and picking read what they need here.
 * They are read as RG (or RED) bytes where the implementation reads them so (half or a quarter of
 * RGBA's bytes, and of the loop over them), else as RGBA; that is asked once, on the first read, since
 * each question waits on the GPU process as the read itself does (the value readout reads at every
 * pointer move).
 */
export function textureCodes(gl: WebGL2RenderingContext, textures: WebGLTexture[], slabs: Slab[], sixteenBit: boolean): CodeReader {
  const own = sixteenBit ? gl.RG : gl.RED;
  let native: boolean | null = null;
  return {
    box(from, to) {
      if (gl.isContextLost()) throw new ContextLostError();
      if (!gl.isTexture(textures[0]!)) throw new Error('this volume is no longer held (another replaced it)');
      const [w, h, d] = [0, 1, 2].map((a) => to[a]! - from[a]! + 1) as [number, number, number];
      const framebuffer = gl.createFramebuffer();
      gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
      gl.pixelStorei(gl.PACK_ALIGNMENT, 1);
      gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, textures[0]!, 0, 0);
      native ??=
        gl.getParameter(gl.IMPLEMENTATION_COLOR_READ_FORMAT) === own &&
        gl.getParameter(gl.IMPLEMENTATION_COLOR_READ_TYPE) === gl.UNSIGNED_BYTE;
      const format = native ? own : gl.RGBA;
      const stride = native ? (sixteenBit ? 2 : 1) : 4;
      const slice = new Uint8Array(w * h * stride);
      const plane = w * h;
      const codes = sixteenBit ? new Uint16Array(plane * d) : new Uint8Array(plane * d);
      let slab = 0;
      for (let z = from[2]!; z <= to[2]!; z++) {
        while (z >= slabs[slab]!.first + slabs[slab]!.count) slab++;
        gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, textures[slab]!, 0, z - slabs[slab]!.first);
        gl.readPixels(from[0]!, from[1]!, w, h, format, gl.UNSIGNED_BYTE, slice);
        const base = (z - from[2]!) * plane;
        if (sixteenBit) for (let i = 0, o = 0; i < plane; i++, o += stride) codes[base + i] = slice[o]! | (slice[o + 1]! << 8);
        else if (native) codes.set(slice, base);
        else for (let i = 0; i < plane; i++) codes[base + i] = slice[4 * i]!;
      }
      gl.pixelStorei(gl.PACK_ALIGNMENT, 4);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.deleteFramebuffer(framebuffer);
      if (gl.isContextLost()) throw new ContextLostError();
      return codes;
    },
  };
}

/**
 * The table texture's format: RGBA32F where 32-bit floats can be filtered (OES_texture_float_linear:
 * full precision, and no half-float conversion at each fetch, measurably faster on SwiftShader),
 * else RGBA16F, which WebGL2 filters everywhere.
 */
export function tableFormat(gl: WebGL2RenderingContext): { internalFormat: number; bytesPerTexel: number } {
  return gl.getExtension('OES_texture_float_linear')
    ? { internalFormat: gl.RGBA32F, bytesPerTexel: 16 }
    : { internalFormat: gl.RGBA16F, bytesPerTexel: 8 };
}

/** A float RGBA table texture, bilinear (format from tableFormat). */
export function createTableTexture(gl: WebGL2RenderingContext, width: number, height: number): WebGLTexture {
  const texture = gl.createTexture();
  if (!texture) throw new Error('could not create a table texture');
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.texStorage2D(gl.TEXTURE_2D, 1, tableFormat(gl).internalFormat, width, height);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  return texture;
}

export function uploadTable(gl: WebGL2RenderingContext, texture: WebGLTexture, width: number, height: number, data: Float32Array): void {
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, width, height, gl.RGBA, gl.FLOAT, data);
}

/** The bricks' empty distances (occupancy.ts emptyDistance) as an R8 3D texture, nearest sampling. */
export function uploadBricks(
  gl: WebGL2RenderingContext,
  texture: WebGLTexture | null,
  counts: [number, number, number],
  distances: Uint8Array,
): WebGLTexture {
  const t = texture ?? gl.createTexture();
  if (!t) throw new Error('could not create the occupancy texture');
  gl.bindTexture(gl.TEXTURE_3D, t);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  gl.texImage3D(gl.TEXTURE_3D, 0, gl.R8, counts[0], counts[1], counts[2], 0, gl.RED, gl.UNSIGNED_BYTE, distances);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  for (const wrap of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) gl.texParameteri(gl.TEXTURE_3D, wrap, gl.CLAMP_TO_EDGE);
  return t;
}

/** The precomputed gradients as an RGBA8 3D texture, trilinear. */
export function uploadGradients(gl: WebGL2RenderingContext, dims: [number, number, number], bytes: Uint8Array): WebGLTexture {
  const texture = gl.createTexture();
  if (!texture) throw new Error('could not create the gradient texture');
  gl.bindTexture(gl.TEXTURE_3D, texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  gl.texStorage3D(gl.TEXTURE_3D, 1, gl.RGBA8, dims[0], dims[1], dims[2]);
  gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, 0, dims[0], dims[1], dims[2], gl.RGBA, gl.UNSIGNED_BYTE, bytes);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  for (const wrap of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) gl.texParameteri(gl.TEXTURE_3D, wrap, gl.CLAMP_TO_EDGE);
  return texture;
}

/**
 * The plan for a volume and its slab textures. A texture the device refuses is tried again in more,
 * smaller slabs, then at reduced resolution: how the device's real limit is found.
 */
export function allocateVolume(
  gl: WebGL2RenderingContext,
  dims: [number, number, number],
  sixteenBit: boolean,
  limits: GpuLimits,
): { plan: VolumePlan; textures: WebGLTexture[] } {
  let tried = limits;
  for (;;) {
    const plan = planVolume(dims, sixteenBit, tried);
    try {
      return { plan, textures: createSlabTextures(gl, plan.dims, plan.slabs, sixteenBit) };
    } catch (err) {
      if (!(err instanceof TextureMemoryError)) throw err;
      tried = smallerLimits(plan, tried, sixteenBit, err);
    }
  }
}

/** The limits to plan with after the device refused `plan`'s textures: slabs half the size, in no more memory; the refusal itself where slabs are already small. */
function smallerLimits(plan: VolumePlan, tried: GpuLimits, sixteenBit: boolean, refusal: TextureMemoryError): GpuLimits {
  const largest = Math.max(...plan.slabs.map((slab) => plan.dims[0] * plan.dims[1] * slab.count)) * (sixteenBit ? 2 : 1);
  if (largest < 4 * 1024 * 1024) throw refusal;
  return { ...tried, maxTextureBytes: largest / 2, budgetBytes: Math.min(tried.budgetBytes, plan.bytes) };
}

/** Textures asked for (requestVolume), and the device's answer to them. */
export interface VolumeRequest {
  plan: VolumePlan;
  textures: WebGLTexture[];
  /** Whether the GPU has got through the request, so that `confirm` will not wait (it never blocks). */
  answered(): boolean;
  /** The device's answer: these textures, or where it refused them, those of a smaller plan (allocateVolume's). */
  confirm(): { plan: VolumePlan; textures: WebGLTexture[] };
  /** Forgets the request without an answer (the caller frees the textures). */
  drop(): void;
}

/**
 * allocateVolume without waiting for the device's answer to the first plan: its textures are asked
 * for now and `confirm` (before the first upload) reads the answer, planning again as allocateVolume
 * does where the device refused them. Waiting costs a round trip to the GPU process while it clears
 * the textures' memory (1.4 s for a 512×512×2048 16-bit CT on SwiftShader), which a montage's first
 * pages, fetched and decoded meanwhile, now overlap; a fence says when the answer is there.
 */
export function requestVolume(
  gl: WebGL2RenderingContext,
  dims: [number, number, number],
  sixteenBit: boolean,
  limits: GpuLimits,
): VolumeRequest {
  const plan = planVolume(dims, sixteenBit, limits);
  clearErrors(gl);
  const textures = createSlabTextures(gl, plan.dims, plan.slabs, sixteenBit, false);
  let fence = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
  gl.flush();
  const drop = () => {
    if (fence) gl.deleteSync(fence);
    fence = null;
  };
  return {
    plan,
    textures,
    answered() {
      if (!fence || gl.isContextLost()) return true;
      if (gl.getSyncParameter(fence, gl.SYNC_STATUS) !== gl.SIGNALED) return false;
      drop();
      return true;
    },
    confirm() {
      drop();
      try {
        refusal(gl, textures, [plan.dims[0], plan.dims[1], plan.slabs[0]!.count]);
        return { plan, textures };
      } catch (err) {
        if (!(err instanceof TextureMemoryError)) throw err;
        return allocateVolume(gl, dims, sixteenBit, smallerLimits(plan, limits, sixteenBit, err));
      }
    },
    drop,
  };
}
