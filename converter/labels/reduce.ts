/**
 * Labels on a coarser grid: each coarse voxel takes the most frequent code of the fine voxels
 * whose centres lie in it, never an average (an average of two codes is a third segment). The
 * coarse grid is the one resample.ts's downsample makes (voxel o's centre at fine coordinate
 * (o + 0.5) · n/m − 0.5), so labels stay over the grey voxels they belong to.
 */
import type { Vec3 } from '../../contracts/montage';

/** For each coarse index along an axis: the fine indices [first, end) whose centres lie in it. */
export function modeSpans(nIn: number, nOut: number): Array<[number, number]> {
  const scale = nIn / nOut;
  return Array.from({ length: nOut }, (_, o) => {
    const first = Math.max(0, Math.ceil(o * scale - 0.5));
    const end = Math.min(nIn, Math.max(first + 1, Math.ceil((o + 1) * scale - 0.5)));
    return [first, end] as [number, number];
  });
}

/** The blocks of an integer box filter (contracts/box-filter.ts): [o·f, min((o + 1)·f, n)). */
export function factorSpans(nIn: number, f: number): Array<[number, number]> {
  return Array.from({ length: Math.ceil(nIn / f) }, (_, o) => [o * f, Math.min(nIn, (o + 1) * f)] as [number, number]);
}

/**
 * The most frequent code in each coarse voxel of the grid resample.ts's downsample makes (a tie
 * goes to a segment over the background, then to the lower code).
 */
export function reduceByMode(codes: Uint8Array | Uint16Array, dims: Vec3, target: Vec3, count: number): Uint8Array | Uint16Array {
  return reduceOverSpans(
    codes,
    dims,
    [0, 1, 2].map((a) => modeSpans(dims[a]!, target[a]!)),
    count,
  );
}

/** The same over the blocks of a box filter by `f` (a renderer's volume held at reduced resolution). */
export function reduceByFactor(codes: Uint8Array | Uint16Array, dims: Vec3, f: number, count: number): Uint8Array | Uint16Array {
  return reduceOverSpans(
    codes,
    dims,
    [0, 1, 2].map((a) => factorSpans(dims[a]!, f)),
    count,
  );
}

function reduceOverSpans(
  codes: Uint8Array | Uint16Array,
  dims: Vec3,
  spans: Array<Array<[number, number]>>,
  count: number,
): Uint8Array | Uint16Array {
  const target = spans.map((s) => s.length) as Vec3;
  const out = new (codes.constructor as new (n: number) => Uint8Array | Uint16Array)(target[0] * target[1] * target[2]);
  const tally = new Uint32Array(count + 1);
  const touched: number[] = [];
  const [nx, ny] = dims;
  let o = 0;
  for (let z = 0; z < target[2]; z++) {
    const [z0, z1] = spans[2]![z]!;
    for (let y = 0; y < target[1]; y++) {
      const [y0, y1] = spans[1]![y]!;
      for (let x = 0; x < target[0]; x++, o++) {
        const [x0, x1] = spans[0]![x]!;
        for (let k = z0; k < z1; k++) {
          for (let j = y0; j < y1; j++) {
            let i = x0 + nx * (j + ny * k);
            for (let e = i + (x1 - x0); i < e; i++) {
              const c = codes[i]!;
              if (tally[c]!++ === 0) touched.push(c);
            }
          }
        }
        let best = 0;
        let bestCount = -1;
        for (const c of touched) {
          const n = tally[c]!;
          if (n > bestCount || (n === bestCount && (best === 0 || (c !== 0 && c < best)))) {
            best = c;
            bestCount = n;
          }
          tally[c] = 0;
        }
        touched.length = 0;
        out[o] = best;
      }
    }
  }
  return out;
}
