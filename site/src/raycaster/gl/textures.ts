import { locateSlice, type MontageManifest } from '../../../../contracts/montage';
import type { VolumeData } from '../volume-data';

/** Creates the volume texture: R8 for 8-bit codes, RG8 (high, low byte) for 16-bit ones; trilinear. */
export function createVolumeTexture(gl: WebGL2RenderingContext, dims: [number, number, number], sixteenBit: boolean): WebGLTexture {
  const texture = gl.createTexture();
  if (!texture) throw new Error('could not create the volume texture');
  gl.bindTexture(gl.TEXTURE_3D, texture);
  gl.texStorage3D(gl.TEXTURE_3D, 1, sixteenBit ? gl.RG8 : gl.R8, dims[0], dims[1], dims[2]);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  for (const wrap of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) gl.texParameteri(gl.TEXTURE_3D, wrap, gl.CLAMP_TO_EDGE);
  return texture;
}

/** Uploads codes held in JavaScript (synthetic volumes). */
export function uploadVolumeData(gl: WebGL2RenderingContext, texture: WebGLTexture, volume: VolumeData): void {
  const [nx, ny, nz] = volume.dims;
  gl.bindTexture(gl.TEXTURE_3D, texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  if (volume.codeMax === 255) {
    gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, 0, nx, ny, nz, gl.RED, gl.UNSIGNED_BYTE, volume.codes as Uint8Array);
  } else {
    const bytes = new Uint8Array(volume.codes.length * 2);
    for (let i = 0; i < volume.codes.length; i++) {
      bytes[2 * i] = volume.codes[i]! >> 8;
      bytes[2 * i + 1] = volume.codes[i]! & 0xff;
    }
    gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, 0, nx, ny, nz, gl.RG, gl.UNSIGNED_BYTE, bytes);
  }
}

/**
 * Uploads decoded montage pages straight into the texture: one sub-rectangle per slice, chosen
 * with UNPACK_SKIP_PIXELS / UNPACK_SKIP_ROWS, no per-voxel JavaScript.
 */
export function uploadMontagePages(gl: WebGL2RenderingContext, texture: WebGLTexture, manifest: MontageManifest, pages: ImageBitmap[]): void {
  const [nx, ny, nz] = manifest.dims;
  const format = manifest.encoding.kind === 'gray16' ? gl.RG : gl.RED;
  gl.bindTexture(gl.TEXTURE_3D, texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
  gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
  gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
  for (let z = 0; z < nz; z++) {
    const { page, x, y } = locateSlice(manifest, z);
    gl.pixelStorei(gl.UNPACK_SKIP_PIXELS, x);
    gl.pixelStorei(gl.UNPACK_SKIP_ROWS, y);
    gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, z, nx, ny, 1, format, gl.UNSIGNED_BYTE, pages[page]!);
  }
  gl.pixelStorei(gl.UNPACK_SKIP_PIXELS, 0);
  gl.pixelStorei(gl.UNPACK_SKIP_ROWS, 0);
}

/** Reads the codes back from the GPU, slice by slice (for the occupancy grid). */
export function readVolumeCodes(gl: WebGL2RenderingContext, texture: WebGLTexture, dims: [number, number, number], sixteenBit: boolean): Uint8Array | Uint16Array {
  const [nx, ny, nz] = dims;
  const framebuffer = gl.createFramebuffer();
  gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
  const slice = new Uint8Array(nx * ny * 4);
  const codes = sixteenBit ? new Uint16Array(nx * ny * nz) : new Uint8Array(nx * ny * nz);
  for (let z = 0; z < nz; z++) {
    gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, texture, 0, z);
    gl.readPixels(0, 0, nx, ny, gl.RGBA, gl.UNSIGNED_BYTE, slice);
    const base = z * nx * ny;
    for (let i = 0; i < nx * ny; i++) codes[base + i] = sixteenBit ? (slice[4 * i]! << 8) | slice[4 * i + 1]! : slice[4 * i]!;
  }
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  gl.deleteFramebuffer(framebuffer);
  return codes;
}

/**
 * The table texture's format: RGBA32F where 32-bit floats can be filtered (OES_texture_float_linear:
 * full precision, and no half-float conversion at each fetch, measurably faster on SwiftShader),
 * else RGBA16F, which WebGL2 filters everywhere.
 */
export function tableFormat(gl: WebGL2RenderingContext): { internalFormat: number; bytesPerTexel: number } {
  return gl.getExtension('OES_texture_float_linear') ? { internalFormat: gl.RGBA32F, bytesPerTexel: 16 } : { internalFormat: gl.RGBA16F, bytesPerTexel: 8 };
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
export function uploadBricks(gl: WebGL2RenderingContext, texture: WebGLTexture | null, counts: [number, number, number], distances: Uint8Array): WebGLTexture {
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
