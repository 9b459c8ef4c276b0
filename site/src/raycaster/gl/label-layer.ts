/**
 * A segmentation on the GPU for the slice views and the raycaster: its codes as one 3D texture on
 * the volume's grid (R8, or RG8 for 16-bit codes: high and low byte), folded into slabs along y
 * where the study is deeper than a texture may be (label-fold.ts), always read with texelFetch (a
 * code is never filtered), and its colour table (code c at texel (c mod 256, c / 256): sRGB and
 * whether shown).
 */
import type { Vec3 } from '../../../../contracts/montage';
import { labelBricks, type LabelBricks } from '../label-bricks';
import { labelFold } from '../label-fold';
import { ContextLostError } from './program';
import { TextureMemoryError } from './textures';

/** The codes of a segmentation on the volume's grid (x fastest). */
export interface LabelData {
  dims: Vec3;
  codes: Uint8Array | Uint16Array;
  sixteen: boolean;
  /** How many segments (the largest code). */
  segments: number;
}

/** How the 3D view draws a segmentation: each shown segment's opacity per voxel, and how much of the grey's stays. */
export interface Labels3d {
  /** 0..1: a shown segment's opacity through one voxel. */
  opacity: number;
  /** 0..1: the grey volume's opacity kept around the segments (0: hidden). */
  context: number;
}

export interface LabelLayer {
  readonly data: LabelData | null;
  /** Slabs of z its texture lays along y (label-fold.ts; 1: the codes' own grid). */
  readonly fold: number;
  /** How the 3D view draws it (null: not at all; the transfer function alone). */
  view3d: Labels3d | null;
  /** Whether each segment (code k + 1) is shown, from the colour table. */
  readonly shown: readonly boolean[];
  /** Which bricks of `size` voxels hold which segments (made once per segmentation and brick size). */
  bricks(size: number): LabelBricks | null;
  /** Puts a segmentation's codes on the GPU (null: none), freeing the last one's texture. */
  set(data: LabelData | null): void;
  /** The colour table: RGBA bytes per code from 0 (code 0 is never drawn); alpha 255 shown, 0 hidden. */
  setColours(rgba: Uint8Array): void;
  /** Binds the codes at `unit` and the colours at `unit + 1` to uLabels and uLabelColours. */
  bind(uniforms: Map<string, WebGLUniformLocation>, unit: number): void;
  /** Bytes of GPU memory it holds. */
  bytes(): number;
  release(): void;
}

/** Texels per row of the colour table. */
export const COLOUR_ROW = 256;

function nearestTexture(gl: WebGL2RenderingContext, target: number): WebGLTexture {
  const texture = gl.createTexture();
  if (!texture || gl.isContextLost()) throw new ContextLostError();
  gl.bindTexture(target, texture);
  gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  for (const wrap of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) gl.texParameteri(target, wrap, gl.CLAMP_TO_EDGE);
  return texture;
}

/** The codes as the texture takes them: bytes, or high and low bytes of each 16-bit code. */
function codeBytes(data: LabelData): Uint8Array {
  if (!data.sixteen) return data.codes as Uint8Array;
  const bytes = new Uint8Array(data.codes.length * 2);
  for (let k = 0; k < data.codes.length; k++) {
    bytes[2 * k] = data.codes[k]! >> 8;
    bytes[2 * k + 1] = data.codes[k]! & 0xff;
  }
  return bytes;
}

/**
 * `changed` is told whenever what the 3D view draws of it may have changed (its occupancy goes
 * stale); `depth` is the deepest texture it may make (the volume plan's slabs'), within the device's 3D texture size.
 */
export function createLabelLayer(
  gl: WebGL2RenderingContext,
  changed: () => void = () => undefined,
  depth: () => number = () => Infinity,
): LabelLayer {
  let data: LabelData | null = null;
  let fold = 1;
  let texels = 0;
  let shown: boolean[] = [];
  let bricks: { size: number; value: LabelBricks } | null = null;
  let codes: WebGLTexture | null = null;
  let colours: WebGLTexture | null = null;
  let colourRows = 0;
  let view3d: Labels3d | null = null;
  const release = () => {
    for (const t of [codes, colours]) if (t) gl.deleteTexture(t);
    codes = colours = null;
    data = null;
    bricks = null;
    colourRows = 0;
    texels = 0;
    fold = 1;
    changed();
  };
  return {
    get data() {
      return data;
    },
    get fold() {
      return fold;
    },
    get view3d() {
      return view3d;
    },
    set view3d(next) {
      if (next?.opacity !== view3d?.opacity || next?.context !== view3d?.context) changed();
      view3d = next;
    },
    get shown() {
      return shown;
    },
    bricks(size) {
      if (!data) return null;
      if (bricks?.size !== size) bricks = { size, value: labelBricks(data.codes, data.dims, size, data.segments) };
      return bricks.value;
    },
    set(next) {
      release();
      if (!next) return;
      const plan = labelFold(next.dims, gl.getParameter(gl.MAX_3D_TEXTURE_SIZE) as number, depth());
      if (!plan) throw new TextureMemoryError(`a ${next.dims.join('×')} segmentation does not fit this device's 3D textures`);
      while (gl.getError() !== gl.NO_ERROR && !gl.isContextLost());
      const texture = nearestTexture(gl, gl.TEXTURE_3D);
      const [tx, ty, tz] = plan.texture;
      gl.texStorage3D(gl.TEXTURE_3D, 1, next.sixteen ? gl.RG8 : gl.R8, tx, ty, tz);
      if (gl.getError() !== gl.NO_ERROR) {
        gl.deleteTexture(texture);
        throw new TextureMemoryError(`the device refused a ${plan.texture.join('×')} label texture`);
      }
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
      // The folded texture's texels are the codes in their own order: whole layers, then the last one's rows.
      const format = next.sixteen ? gl.RG : gl.RED;
      const bytes = codeBytes(next);
      const perTexel = next.sixteen ? 2 : 1;
      const [nx, ny, nz] = next.dims;
      const whole = Math.floor(nz / plan.fold);
      if (whole > 0)
        gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, 0, tx, ty, whole, format, gl.UNSIGNED_BYTE, bytes.subarray(0, tx * ty * whole * perTexel));
      const rest = nz - whole * plan.fold;
      if (rest > 0)
        gl.texSubImage3D(
          gl.TEXTURE_3D,
          0,
          0,
          0,
          whole,
          tx,
          ny * rest,
          1,
          format,
          gl.UNSIGNED_BYTE,
          bytes.subarray(tx * ty * whole * perTexel, nx * ny * nz * perTexel),
        );
      fold = plan.fold;
      texels = tx * ty * tz;
      codes = texture;
      data = next;
      changed();
    },
    setColours(rgba) {
      const rows = Math.max(1, Math.ceil(rgba.length / 4 / COLOUR_ROW));
      const padded = new Uint8Array(rows * COLOUR_ROW * 4);
      padded.set(rgba.subarray(0, padded.length));
      colours ??= nearestTexture(gl, gl.TEXTURE_2D);
      gl.bindTexture(gl.TEXTURE_2D, colours);
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, COLOUR_ROW, rows, 0, gl.RGBA, gl.UNSIGNED_BYTE, padded);
      colourRows = rows;
      const next = Array.from({ length: rgba.length / 4 - 1 }, (_, k) => rgba[(k + 1) * 4 + 3]! > 0);
      if (next.some((v, k) => v !== shown[k]) || next.length !== shown.length) changed();
      shown = next;
    },
    bind(uniforms, unit) {
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(gl.TEXTURE_3D, codes);
      gl.uniform1i(uniforms.get('uLabels') ?? null, unit);
      gl.activeTexture(gl.TEXTURE0 + unit + 1);
      gl.bindTexture(gl.TEXTURE_2D, colours);
      gl.uniform1i(uniforms.get('uLabelColours') ?? null, unit + 1);
      gl.uniform1i(uniforms.get('uLabelFold') ?? null, fold);
    },
    bytes() {
      return texels * (data?.sixteen ? 2 : 1) + colourRows * COLOUR_ROW * 4;
    },
    release,
  };
}
