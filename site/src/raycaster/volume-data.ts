import type { Vec3 } from '../../../contracts/montage';
import type { VolumeGeometry } from './camera';
import type { PatientGeometry } from './slice-geometry';
import type { ValueDomain } from './transfer-function';

/**
 * Voxel codes held in JavaScript (synthetic volumes, or read back from the GPU): x fastest.
 * Normalised sample values are code / codeMax, as the shader computes them.
 */
export interface VolumeData extends VolumeGeometry {
  codes: Uint8Array | Uint16Array;
  codeMax: 255 | 65535;
  /** Patient mm of voxel (0, 0, 0)'s centre; absent: the volume is centred on the patient origin. */
  origin?: Vec3;
}

/** The eight neighbours and weights of a trilinear fetch at texture coordinates, clamped as OpenGL does. */
export function trilinearCorners(dims: [number, number, number], tx: number, ty: number, tz: number) {
  const [nx, ny, nz] = dims;
  const coord = (t: number, n: number) => Math.min(n - 1, Math.max(0, t * n - 0.5));
  const u = coord(tx, nx);
  const v = coord(ty, ny);
  const w = coord(tz, nz);
  const x0 = Math.floor(u);
  const y0 = Math.floor(v);
  const z0 = Math.floor(w);
  return {
    x0,
    y0,
    z0,
    x1: Math.min(x0 + 1, nx - 1),
    y1: Math.min(y0 + 1, ny - 1),
    z1: Math.min(z0 + 1, nz - 1),
    fx: u - x0,
    fy: v - y0,
    fz: w - z0,
  };
}

/** Trilinear interpolation of `at(x, y, z)` with the given corners. */
export function trilinear(k: ReturnType<typeof trilinearCorners>, at: (x: number, y: number, z: number) => number): number {
  const lerp = (a: number, b: number, f: number) => a + (b - a) * f;
  const c00 = lerp(at(k.x0, k.y0, k.z0), at(k.x1, k.y0, k.z0), k.fx);
  const c10 = lerp(at(k.x0, k.y1, k.z0), at(k.x1, k.y1, k.z0), k.fx);
  const c01 = lerp(at(k.x0, k.y0, k.z1), at(k.x1, k.y0, k.z1), k.fx);
  const c11 = lerp(at(k.x0, k.y1, k.z1), at(k.x1, k.y1, k.z1), k.fx);
  return lerp(lerp(c00, c10, k.fy), lerp(c01, c11, k.fy), k.fz);
}

/** Trilinear sample at texture coordinates (0..1 per axis), clamped to the edge as OpenGL does. */
export function sampleTrilinear(volume: VolumeData, tx: number, ty: number, tz: number): number {
  const [nx, ny] = volume.dims;
  const c = volume.codes;
  return trilinear(trilinearCorners(volume.dims, tx, ty, tz), (x, y, z) => c[x + nx * (y + ny * z)]!) / volume.codeMax;
}

/** A volume from a function of voxel coordinates returning codes. */
export function syntheticVolume(
  dims: Vec3,
  spacing: Vec3,
  codeMax: 255 | 65535,
  code: (x: number, y: number, z: number) => number,
  axes: [Vec3, Vec3, Vec3] = [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ],
): VolumeData {
  const codes = codeMax === 255 ? new Uint8Array(dims[0] * dims[1] * dims[2]) : new Uint16Array(dims[0] * dims[1] * dims[2]);
  let i = 0;
  for (let z = 0; z < dims[2]; z++)
    for (let y = 0; y < dims[1]; y++)
      for (let x = 0; x < dims[0]; x++) codes[i++] = Math.max(0, Math.min(codeMax, Math.round(code(x, y, z))));
  return { dims, spacing, axes, codes, codeMax };
}

/**
 * A volume's stored codes, read where they are held: the codes of a box of voxels (`from` to `to`,
 * inclusive, clamped by the caller to the volume), x fastest. A montage's codes are held once, in
 * its textures (gl/textures.ts textureCodes); a volume held in JavaScript reads its array.
 */
export interface CodeReader {
  box(from: readonly number[], to: readonly number[]): Uint8Array | Uint16Array;
}

/** A reader over codes held in JavaScript. */
export function arrayReader(codes: Uint8Array | Uint16Array, dims: readonly number[]): CodeReader {
  const [nx, ny] = dims as [number, number];
  return {
    box(from, to) {
      const [w, h, d] = [0, 1, 2].map((a) => to[a]! - from[a]! + 1) as [number, number, number];
      const out = new (codes.constructor as Uint8ArrayConstructor | Uint16ArrayConstructor)(w * h * d);
      for (let z = 0; z < d; z++)
        for (let y = 0; y < h; y++) {
          const at = from[0]! + nx * (from[1]! + y + ny * (from[2]! + z));
          out.set(codes.subarray(at, at + w), (z * h + y) * w);
        }
      return out;
    },
  };
}

/** Every code of a volume, x fastest: its array where it is held in JavaScript, else read through its reader (a transient copy). */
export function allCodes(volume: Pick<LoadedVolume, 'dims' | 'codes' | 'reader'>): Uint8Array | Uint16Array {
  return (
    volume.codes ??
    volume.reader.box(
      [0, 0, 0],
      volume.dims.map((n) => n - 1),
    )
  );
}

/** A volume as the renderer holds it: geometry, how codes map to physical values, and where its codes are read. */
export interface LoadedVolume extends PatientGeometry {
  sixteenBit: boolean;
  /** Physical values at normalised sample values 0 and 1. */
  domain: ValueDomain;
  /** The codes, where they are held in JavaScript (synthetic and downsampled volumes); absent for a montage held in its textures. */
  codes?: Uint8Array | Uint16Array;
  /** The codes, read on demand wherever they are held. */
  reader: CodeReader;
  /** Precomputed gradients (gradients.ts), made the first time lighting is used. */
  gradients?: Uint8Array;
}
