import { TABLE_SIZE } from './transfer-function';
import type { VolumeData } from './volume-data';

/**
 * Bricks in a grid at most: the occupancy flags and their distances are rebuilt at every TF edit,
 * so this bounds that work (64³ bricks: about 40 ms here).
 */
export const MAX_BRICKS = 1 << 18;

/**
 * Voxels per brick side: 4 (small bricks leave fewer air samples before the first visible one)
 * unless the grid would then exceed MAX_BRICKS, else the next power of two that fits.
 */
export function brickSize(dims: [number, number, number]): number {
  let size = 4;
  while (Math.ceil(dims[0] / size) * Math.ceil(dims[1] / size) * Math.ceil(dims[2] / size) > MAX_BRICKS) size *= 2;
  return size;
}

/** Per brick, the smallest and largest code that trilinear samples inside it can see (one voxel of apron). */
export interface BrickRanges {
  /** Voxels per brick side. */
  size: number;
  counts: [number, number, number];
  min: Uint16Array;
  max: Uint16Array;
}

/** The bricks' grid for a volume of these dimensions, every range still empty (min 65535, max 0). */
export function emptyRanges(dims: [number, number, number], size = brickSize(dims)): BrickRanges {
  const counts: [number, number, number] = [Math.ceil(dims[0] / size), Math.ceil(dims[1] / size), Math.ceil(dims[2] / size)];
  const bricks = counts[0] * counts[1] * counts[2];
  return { size, counts, min: new Uint16Array(bricks).fill(65535), max: new Uint16Array(bricks) };
}

const spanFirst = (b: number, size: number) => Math.max(0, b * size - 1);
const spanLast = (b: number, size: number, n: number) => Math.min(n - 1, b * size + size);

/**
 * Layers of the brick grid, `first` along z and those after it (cx × cy bricks each, x fastest):
 * what a page's slices can reach of the ranges (a decoded page's), or the whole grid (BrickRanges'
 * arrays).
 */
export interface BrickLayers {
  first: number;
  min: Uint16Array;
  max: Uint16Array;
}

/**
 * Brick b along an axis covers voxels b·size − 1 … b·size + size (its own and one each side,
 * clamped to the volume), so slices first … first + count − 1 of a volume nz deep reach these
 * layers of bricks.
 */
export function layerSpan(firstSlice: number, sliceCount: number, nz: number, size: number): { first: number; count: number } {
  const first = Math.floor(Math.max(0, firstSlice - 1) / size);
  const last = Math.min(Math.floor(Math.min(nz - 1, firstSlice + sliceCount) / size), Math.ceil(nz / size) - 1);
  return { first, count: last - first + 1 };
}

/** Per row of a slice, per x brick, the range of the row's codes the brick sees (rowRanges fills it). */
export interface SliceRows {
  cx: number;
  min: Uint16Array;
  max: Uint16Array;
}

export function sliceRows(nx: number, ny: number, size: number): SliceRows {
  const cx = Math.ceil(nx / size);
  return { cx, min: new Uint16Array(cx * ny), max: new Uint16Array(cx * ny) };
}

/** Row y's ranges per x brick, from its nx codes at `row` of `codes` (a decoder calls it on each row it has just written, still in cache). */
export function rowRanges(codes: ArrayLike<number>, row: number, nx: number, size: number, rows: SliceRows, y: number): void {
  const { cx } = rows;
  for (let bx = 0; bx < cx; bx++) {
    let lo = 65535;
    let hi = 0;
    for (let x = row + spanFirst(bx, size), end = row + spanLast(bx, size, nx); x <= end; x++) {
      const v = codes[x]!;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    rows.min[bx + cx * y] = lo;
    rows.max[bx + cx * y] = hi;
  }
}

/**
 * Folds slice z's row ranges (cx x bricks a row, ny rows: rowRanges') into the layers of `into`
 * whose bricks see slice z: per (x, y) brick, the range over its rows, then into each such layer.
 * Separable (rows, then bricks of rows, then layers), so each voxel is read about once instead of
 * once per brick that sees it, and nothing is allocated: a page's decode calls it a slice at a time.
 */
export function foldSliceRows(
  rows: Pick<SliceRows, 'min' | 'max'>,
  [cx, ny]: [number, number],
  size: number,
  z: number,
  nz: number,
  into: BrickLayers,
): void {
  const cy = Math.ceil(ny / size);
  const plane = cx * cy;
  const layers = into.min.length / plane;
  const reach = layerSpan(z, 1, nz, size);
  const l0 = Math.max(0, reach.first - into.first);
  const l1 = Math.min(layers - 1, reach.first + reach.count - 1 - into.first);
  for (let by = 0; by < cy; by++)
    for (let bx = 0; bx < cx; bx++) {
      let lo = 65535;
      let hi = 0;
      for (let y = spanFirst(by, size), end = spanLast(by, size, ny); y <= end; y++) {
        const a = rows.min[bx + cx * y]!;
        const b = rows.max[bx + cx * y]!;
        if (a < lo) lo = a;
        if (b > hi) hi = b;
      }
      for (let l = l0, at = l0 * plane + bx + cx * by; l <= l1; l++, at += plane) {
        if (lo < into.min[at]!) into.min[at] = lo;
        if (hi > into.max[at]!) into.max[at] = hi;
      }
    }
}

/** A page's layers (BrickLayers, from its decode) folded into the volume's ranges: pages share the layers at their borders. */
export function foldLayers(ranges: BrickRanges, layers: BrickLayers): void {
  const { min, max } = ranges;
  const offset = layers.first * ranges.counts[0] * ranges.counts[1];
  for (let i = 0; i < layers.min.length; i++) {
    if (layers.min[i]! < min[offset + i]!) min[offset + i] = layers.min[i]!;
    if (layers.max[i]! > max[offset + i]!) max[offset + i] = layers.max[i]!;
  }
}

/** The brick ranges of a volume held in JavaScript: each slice's rows' ranges, folded into the bricks. */
export function brickRanges(volume: Pick<VolumeData, 'dims' | 'codes'>, size = brickSize(volume.dims)): BrickRanges {
  const [nx, ny, nz] = volume.dims;
  const ranges = emptyRanges(volume.dims, size);
  const rows = sliceRows(nx, ny, size);
  const whole: BrickLayers = { first: 0, min: ranges.min, max: ranges.max };
  for (let z = 0; z < nz; z++) {
    for (let y = 0; y < ny; y++) rowRanges(volume.codes, (z * ny + y) * nx, nx, size, rows, y);
    foldSliceRows(rows, [rows.cx, ny], size, z, nz, whole);
  }
  return ranges;
}

/** 1 for bricks that can show something under this TF table, 0 for bricks rays may jump over. */
export function occupancy(ranges: Pick<BrickRanges, 'min' | 'max'>, tfTable: Float32Array, codeMax: number, n = TABLE_SIZE): Uint8Array {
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
export function occupiedBox(
  flags: Uint8Array,
  counts: [number, number, number],
  dims: [number, number, number],
  size: number,
): { min: [number, number, number]; max: [number, number, number] } | null {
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
  const fraction = (brick: number, axis: number) => Math.min(1, Math.max(0, (brick * size) / dims[axis]!));
  return {
    min: [fraction(lo[0]!, 0), fraction(lo[1]!, 1), fraction(lo[2]!, 2)],
    max: [fraction(hi[0]! + 1, 0), fraction(hi[1]! + 1, 1), fraction(hi[2]! + 1, 2)],
  };
}

/**
 * Faces at most for occupiedFaces: beyond this (bricks scattered like noise) rasterising them would
 * cost more than the air samples it saves, and the buffer would grow past a few megabytes.
 */
export const MAX_FACES = 1 << 17;

/**
 * The faces between bricks that can show something and empty bricks (or the grid's outside), as
 * triangles in texture space (x, y, z per vertex, 0..1, partial bricks clamped to the volume),
 * each wound counter-clockwise seen from outside. Rasterised, the nearest of them is where a ray
 * first meets an occupied brick. Null when there are more than `maxFaces`. Runs at every TF edit,
 * so it counts first and fills one array.
 */
export function occupiedFaces(
  flags: Uint8Array,
  counts: [number, number, number],
  dims: [number, number, number],
  size: number,
  maxFaces = MAX_FACES,
): Float32Array | null {
  const [cx, cy] = counts;
  const strides = [1, cx, cx * cy];
  const shown = (b: number, at: number[], axis: number, side: number) => {
    const n = at[axis]! + (side ? 1 : -1);
    return n >= 0 && n < counts[axis]! && flags[b + (side ? strides[axis]! : -strides[axis]!)] === 1;
  };
  const at = [0, 0, 0];
  // Calls visit for each face to emit, with `at` set to its brick's coordinates.
  const each = (visit: (axis: number, side: number) => void) => {
    for (let b = 0; b < flags.length; b++) {
      if (flags[b] !== 1) continue;
      at[0] = b % cx;
      at[1] = Math.floor(b / cx) % cy;
      at[2] = Math.floor(b / (cx * cy));
      for (let axis = 0; axis < 3; axis++) for (let side = 0; side < 2; side++) if (!shown(b, at, axis, side)) visit(axis, side);
    }
  };
  let faces = 0;
  each(() => faces++);
  if (faces > maxFaces) return null;
  const out = new Float32Array(faces * 18);
  const edge = (brick: number, axis: number) => Math.min(1, (brick * size) / dims[axis]!);
  // The two triangles of a face as (b, c) corners, b and c the axes after the normal's in cyclic
  // order (so b × c is the normal): counter-clockwise from outside on the + side, reversed on the −.
  const plus = [0, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 1];
  const minus = [0, 0, 1, 1, 1, 0, 0, 0, 0, 1, 1, 1];
  let o = 0;
  each((axis, side) => {
    const bAxis = (axis + 1) % 3;
    const cAxis = (axis + 2) % 3;
    const plane = edge(at[axis]! + side, axis);
    const corners = side ? plus : minus;
    for (let v = 0; v < 12; v += 2) {
      out[o + axis] = plane;
      out[o + bAxis] = edge(at[bAxis]! + corners[v]!, bAxis);
      out[o + cAxis] = edge(at[cAxis]! + corners[v + 1]!, cAxis);
      o += 3;
    }
  });
  return out;
}
