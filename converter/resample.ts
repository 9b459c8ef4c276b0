import type { Vec3 } from '../contracts/montage';
import type { Affine, Volume, VoxelArray } from './volume';

/** Precomputed tent-filter taps: for each output sample, the input indices and weights it blends. */
function taps(nIn: number, nOut: number): Array<{ first: number; weights: number[] }> {
  const scale = nIn / nOut;
  const radius = Math.max(1, scale);
  return Array.from({ length: nOut }, (_, o) => {
    const centre = (o + 0.5) * scale - 0.5;
    const first = Math.max(0, Math.ceil(centre - radius));
    const last = Math.min(nIn - 1, Math.floor(centre + radius));
    const weights: number[] = [];
    for (let i = first; i <= last; i++) weights.push(Math.max(0, 1 - Math.abs(i - centre) / radius));
    const sum = weights.reduce((a, b) => a + b, 0) || 1;
    return { first, weights: weights.map((w) => w / sum) };
  });
}

/** Filters and decimates one axis (tent filter as wide as the step, so nothing aliases). */
function resampleAxis(src: Float32Array, dims: Vec3, axis: number, nOut: number): { data: Float32Array; dims: Vec3 } {
  const outDims = [...dims] as Vec3;
  outDims[axis] = nOut;
  const strides = [1, dims[0], dims[0] * dims[1]];
  const outStrides = [1, outDims[0], outDims[0] * outDims[1]];
  const out = new Float32Array(outDims[0] * outDims[1] * outDims[2]);
  const plan = taps(dims[axis]!, nOut);
  const [a, b] = [0, 1, 2].filter((x) => x !== axis) as [number, number];
  const stride = strides[axis]!;
  for (let j = 0; j < dims[b]!; j++) {
    for (let i = 0; i < dims[a]!; i++) {
      const base = i * strides[a]! + j * strides[b]!;
      const outBase = i * outStrides[a]! + j * outStrides[b]!;
      for (let o = 0; o < nOut; o++) {
        const { first, weights } = plan[o]!;
        let sum = 0;
        for (let t = 0; t < weights.length; t++) sum += src[base + (first + t) * stride]! * weights[t]!;
        out[outBase + o * outStrides[axis]!] = sum;
      }
    }
  }
  return { data: out, dims: outDims };
}

/** The grid size after fitting the largest side into maxDim, keeping the aspect ratio. */
export function downsampledDims(dims: Vec3, maxDim: number): Vec3 {
  const largest = Math.max(...dims);
  if (largest <= maxDim) return dims;
  const f = largest / maxDim;
  return dims.map((n) => Math.max(1, Math.min(maxDim, Math.round(n / f)))) as Vec3;
}

/** The affine of a grid downsampled from `dims` to `target` over the same box. */
export function downsampledAffine(affine: Affine, dims: Vec3, target: Vec3): Affine {
  return affine.map((row, r) => {
    if (r === 3) return [...row];
    const scaled = [0, 1, 2].map((c) => row[c]! * (dims[c]! / target[c]!));
    // Output voxel 0 sits at input coordinate (0.5 * scale - 0.5) along each axis.
    const origin = row[3]! + [0, 1, 2].reduce((sum, c) => sum + row[c]! * (0.5 * (dims[c]! / target[c]!) - 0.5), 0);
    return [...scaled, origin];
  }) as Affine;
}

/** Downsamples a volume so no side exceeds maxDim, with proper low-pass filtering; same voxel type. */
export function downsample(volume: Volume, maxDim: number): Volume {
  const target = downsampledDims(volume.dims, maxDim);
  if (target.every((n, i) => n === volume.dims[i])) return volume;
  let data: Float32Array = Float32Array.from(volume.data);
  let dims = volume.dims;
  for (let axis = 0; axis < 3; axis++) {
    if (target[axis] === dims[axis]) continue;
    ({ data, dims } = resampleAxis(data, dims, axis, target[axis]!));
  }
  const Type = volume.data.constructor as new (n: number) => VoxelArray;
  const integer = !(volume.data instanceof Float32Array || volume.data instanceof Float64Array);
  const out = new Type(data.length);
  for (let i = 0; i < data.length; i++) out[i] = integer ? Math.round(data[i]!) : data[i]!;
  const affine = downsampledAffine(volume.affine, volume.dims, target);
  return {
    ...volume,
    dims: target,
    data: out,
    affine,
    notes: [...volume.notes, `downsampled from ${volume.dims.join('×')} to ${target.join('×')} (--max-dim ${maxDim})`],
  };
}
