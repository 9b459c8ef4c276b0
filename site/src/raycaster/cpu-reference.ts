import { clipToObject, extentMm, rayThrough, type CameraState } from './camera';
import { clippedRange } from './ray-box';
import { stepMm, type RenderParams } from './render-params';
import { TABLE_SIZE } from './transfer-function';
import { sampleTrilinear, type VolumeData } from './volume-data';
import { sampleGradient } from './gradients';

/** The classification tables a frame uses (see preintegration.ts), as the GPU gets them. */
export interface Tables {
  preintegrated: Float32Array;
  post: Float32Array;
}

/** What lighting reads: the precomputed gradient bytes (gradients.ts). */
export type Gradients = Uint8Array;

/** Bilinear lookup in an n × n RGBA table at (front, back), texel centres at i / (n - 1). */
function lookup2d(table: Float32Array, sf: number, sb: number, n: number, out: number[]): void {
  const u = Math.min(n - 1, Math.max(0, sf * (n - 1)));
  const v = Math.min(n - 1, Math.max(0, sb * (n - 1)));
  const u0 = Math.floor(u);
  const v0 = Math.floor(v);
  const u1 = Math.min(u0 + 1, n - 1);
  const v1 = Math.min(v0 + 1, n - 1);
  const fu = u - u0;
  const fv = v - v0;
  for (let ch = 0; ch < 4; ch++) {
    const a = table[4 * (v0 * n + u0) + ch]!;
    const b = table[4 * (v0 * n + u1) + ch]!;
    const c = table[4 * (v1 * n + u0) + ch]!;
    const d = table[4 * (v1 * n + u1) + ch]!;
    out[ch] = (a + (b - a) * fu) * (1 - fv) + (c + (d - c) * fu) * fv;
  }
}

/** Linear lookup in an n-entry RGBA table at normalised value s, entries at i / (n - 1) (the post-classification table). */
export function lookup1d(table: Float32Array, s: number, n: number, out: number[]): void {
  const u = Math.min(n - 1, Math.max(0, s * (n - 1)));
  const u0 = Math.floor(u);
  const u1 = Math.min(u0 + 1, n - 1);
  const f = u - u0;
  for (let ch = 0; ch < 4; ch++) out[ch] = table[4 * u0 + ch]! + (table[4 * u1 + ch]! - table[4 * u0 + ch]!) * f;
}

/**
 * The reference renderer: the same volume rendering integral as raycast.frag.glsl, in float64,
 * with the same ray set-up, sample positions (no jitter), tables and Blinn-Phong headlight.
 * Returns RGBA bytes, rows bottom-up as gl.readPixels gives them, colour premultiplied.
 */
export function renderReference(
  volume: VolumeData,
  camera: CameraState,
  params: RenderParams,
  tables: Tables,
  width: number,
  height: number,
  gradients?: Gradients,
): Uint8ClampedArray {
  if (params.lighting.enabled && params.mode === 'composite' && !gradients) throw new Error('lighting needs the gradient bytes');
  const out = new Uint8ClampedArray(width * height * 4);
  const extent = extentMm(volume);
  const inverse = clipToObject(camera, volume, width / height);
  const step = stepMm(params, volume.spacing);
  const n = TABLE_SIZE;
  const c = [0, 0, 0, 0];
  const sample = (p: number[]) => sampleTrilinear(volume, p[0]! / extent[0], p[1]! / extent[1], p[2]! / extent[2]);
  const g = [0, 0, 0, 0];
  const shade = (p: number[], dir: ArrayLike<number>) => {
    const { ambient, diffuse, specular, shininess } = params.lighting;
    sampleGradient(gradients!, volume.dims, p[0]! / extent[0], p[1]! / extent[1], p[2]! / extent[2], g);
    const normal = [g[0]! * 2 - 1, g[1]! * 2 - 1, g[2]! * 2 - 1];
    const length = Math.hypot(normal[0]!, normal[1]!, normal[2]!);
    if (g[3]! < 0.5 / 255 || length < 1e-3) {
      for (let ch = 0; ch < 3; ch++) c[ch]! *= ambient + diffuse;
      return;
    }
    const cos = Math.abs((normal[0]! * dir[0]! + normal[1]! * dir[1]! + normal[2]! * dir[2]!) / length);
    const spec = specular * Math.pow(cos, shininess) * c[3]!;
    for (let ch = 0; ch < 3; ch++) c[ch] = c[ch]! * (ambient + diffuse * cos) + spec;
  };
  for (let py = 0; py < height; py++) {
    for (let px = 0; px < width; px++) {
      const ray = rayThrough(inverse, ((px + 0.5) / width) * 2 - 1, ((py + 0.5) / height) * 2 - 1);
      const range = clippedRange(ray.origin, ray.direction, extent, params.clip);
      const o = 4 * (py * width + px);
      if (!range) continue;
      const [tNear, tFar] = range;
      const at = (t: number) => [0, 1, 2].map((a) => ray.origin[a]! + t * ray.direction[a]!);
      let t = tNear;
      if (params.mode !== 'composite') {
        let acc = params.mode === 'minip' ? Infinity : params.mode === 'mip' ? -Infinity : 0;
        let count = 0;
        for (; t <= tFar; t += step, count++) {
          const s = sample(at(t));
          acc = params.mode === 'mip' ? Math.max(acc, s) : params.mode === 'minip' ? Math.min(acc, s) : acc + s;
        }
        if (params.mode === 'average') acc /= Math.max(1, count);
        const [w0, w1] = params.window;
        const grey = Math.min(1, Math.max(0, (acc - w0) / (w1 - w0)));
        out.set([grey * 255, grey * 255, grey * 255, 255], o);
        continue;
      }
      const acc = [0, 0, 0, 0];
      const blend = () => {
        const k = 1 - acc[3]!;
        for (let ch = 0; ch < 4; ch++) acc[ch]! += k * c[ch]!;
      };
      let sPrev = sample(at(t));
      if (params.classification === 'post') {
        lookup1d(tables.post, sPrev, n, c);
        if (c[3]! > 0 && params.lighting.enabled) shade(at(t), ray.direction);
        blend();
      }
      while (acc[3]! < params.earlyTermination) {
        const tNext = t + step;
        if (tNext > tFar) break;
        const p = at(tNext);
        const s = sample(p);
        if (params.classification === 'post') lookup1d(tables.post, s, n, c);
        else lookup2d(tables.preintegrated, sPrev, s, n, c);
        if (c[3]! > 0 && params.lighting.enabled) shade(p, ray.direction);
        blend();
        sPrev = s;
        t = tNext;
      }
      out.set([acc[0]! * 255, acc[1]! * 255, acc[2]! * 255, acc[3]! * 255], o);
    }
  }
  return out;
}

/** Share of pixels within `tolerance` per channel, and the PSNR (dB) of b against a. */
export function compareImages(
  a: ArrayLike<number>,
  b: ArrayLike<number>,
  tolerance = 2,
): { withinTolerance: number; psnr: number; maxDiff: number } {
  let within = 0;
  let squared = 0;
  let maxDiff = 0;
  const pixels = a.length / 4;
  for (let p = 0; p < pixels; p++) {
    let ok = true;
    for (let ch = 0; ch < 4; ch++) {
      const d = Math.abs(a[4 * p + ch]! - b[4 * p + ch]!);
      squared += d * d;
      maxDiff = Math.max(maxDiff, d);
      if (d > tolerance) ok = false;
    }
    if (ok) within++;
  }
  const mse = squared / a.length;
  return { withinTolerance: within / pixels, psnr: mse === 0 ? Infinity : 10 * Math.log10((255 * 255) / mse), maxDiff };
}
