import { TABLE_SIZE } from './transfer-function';
import type { VolumeData } from './volume-data';

/** Voxels per brick side of the occupancy grid. */
export const BRICK = 4;

/** Per brick, the smallest and largest code that trilinear samples inside it can see (one voxel of apron). */
export interface BrickRanges {
  counts: [number, number, number];
  min: Uint16Array;
  max: Uint16Array;
}

export function brickRanges(volume: Pick<VolumeData, 'dims' | 'codes'>): BrickRanges {
  const [nx, ny, nz] = volume.dims;
  const counts: [number, number, number] = [Math.ceil(nx / BRICK), Math.ceil(ny / BRICK), Math.ceil(nz / BRICK)];
  const total = counts[0] * counts[1] * counts[2];
  const min = new Uint16Array(total).fill(65535);
  const max = new Uint16Array(total);
  const codes = volume.codes;
  // Each voxel counts for every brick whose apron reaches it (its own and, at brick borders, the neighbour).
  const bricksOf = (i: number, n: number) => {
    const own = Math.floor(i / BRICK);
    const lo = Math.floor(Math.max(0, i - 1) / BRICK);
    const hi = Math.min(Math.floor(Math.min(n - 1, i + 1) / BRICK), Math.ceil(n / BRICK) - 1);
    return [Math.min(lo, own), Math.max(hi, own)] as const;
  };
  const bx = Array.from({ length: nx }, (_, i) => bricksOf(i, nx));
  const by = Array.from({ length: ny }, (_, i) => bricksOf(i, ny));
  const bz = Array.from({ length: nz }, (_, i) => bricksOf(i, nz));
  let v = 0;
  for (let z = 0; z < nz; z++) {
    const [z0, z1] = bz[z]!;
    for (let y = 0; y < ny; y++) {
      const [y0, y1] = by[y]!;
      for (let x = 0; x < nx; x++, v++) {
        const code = codes[v]!;
        const [x0, x1] = bx[x]!;
        for (let k = z0; k <= z1; k++)
          for (let j = y0; j <= y1; j++)
            for (let i = x0; i <= x1; i++) {
              const b = i + counts[0] * (j + counts[1] * k);
              if (code < min[b]!) min[b] = code;
              if (code > max[b]!) max[b] = code;
            }
      }
    }
  }
  return { counts, min, max };
}

/** 1 for bricks that can show something under this TF table, 0 for bricks rays may jump over. */
export function occupancy(ranges: BrickRanges, tfTable: Float32Array, codeMax: number, n = TABLE_SIZE): Uint8Array {
  // This runs at every TF edit: per entry, the first entry at or after it with some opacity, so
  // each brick costs one lookup instead of a scan of its range.
  const nextVisible = new Int32Array(n + 1).fill(n);
  for (let i = n - 1; i >= 0; i--) nextVisible[i] = tfTable[4 * i + 3]! > 0 ? i : nextVisible[i + 1]!;
  const flags = new Uint8Array(ranges.min.length);
  for (let b = 0; b < flags.length; b++) {
    const lo = Math.floor((ranges.min[b]! / codeMax) * (n - 1));
    const hi = Math.ceil((ranges.max[b]! / codeMax) * (n - 1));
    flags[b] = nextVisible[Math.max(0, lo)]! <= hi ? 1 : 0;
  }
  return flags;
}

/**
 * For skipping several bricks at once: per brick, 0 when it can show something, else its
 * Chebyshev distance (in bricks, at most 255) to the nearest such brick. Every brick closer than
 * that distance is empty too, so a ray may jump over the whole cube of them.
 */
export function emptyDistance(flags: Uint8Array, counts: [number, number, number]): Uint8Array {
  const [cx, cy, cz] = counts;
  const distance = new Uint8Array(flags.length).fill(255);
  const queue: number[] = [];
  for (let b = 0; b < flags.length; b++) {
    if (flags[b]) {
      distance[b] = 0;
      queue.push(b);
    }
  }
  // Breadth-first over the 26 neighbours gives the Chebyshev distance.
  for (let head = 0; head < queue.length; head++) {
    const b = queue[head]!;
    const x = b % cx;
    const y = Math.floor(b / cx) % cy;
    const z = Math.floor(b / (cx * cy));
    const next = distance[b]! + 1;
    if (next > 255) continue;
    for (let dz = -1; dz <= 1; dz++)
      for (let dy = -1; dy <= 1; dy++)
        for (let dx = -1; dx <= 1; dx++) {
          const nx = x + dx;
          const ny = y + dy;
          const nz = z + dz;
          if (nx < 0 || ny < 0 || nz < 0 || nx >= cx || ny >= cy || nz >= cz) continue;
          const n = nx + cx * (ny + cy * nz);
          if (distance[n]! > next) {
            distance[n] = next;
            queue.push(n);
          }
        }
  }
  return distance;
}

/**
 * The box (texture space, 0..1 per axis) around every brick that can show something, or null when
 * none can: rays that miss it see nothing, and rays that hit it can start at its entry.
 */
export function occupiedBox(flags: Uint8Array, counts: [number, number, number], dims: [number, number, number]): { min: [number, number, number]; max: [number, number, number] } | null {
  const [cx, cy] = counts;
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let b = 0; b < flags.length; b++) {
    if (!flags[b]) continue;
    const at = [b % cx, Math.floor(b / cx) % cy, Math.floor(b / (cx * cy))];
    for (let axis = 0; axis < 3; axis++) {
      lo[axis] = Math.min(lo[axis]!, at[axis]!);
      hi[axis] = Math.max(hi[axis]!, at[axis]!);
    }
  }
  if (lo[0] === Infinity) return null;
  const fraction = (brick: number, axis: number) => Math.min(1, Math.max(0, (brick * BRICK) / dims[axis]!));
  return { min: [fraction(lo[0]!, 0), fraction(lo[1]!, 1), fraction(lo[2]!, 2)], max: [fraction(hi[0]! + 1, 0), fraction(hi[1]! + 1, 1), fraction(hi[2]! + 1, 2)] };
}
