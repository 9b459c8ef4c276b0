/**
 * Putting a label map on the study's grid: as it is when both share one grid (the usual case: a
 * model's output for that very study), otherwise by nearest-neighbour sampling through both files'
 * patient coordinates (RAS mm), refused when the two do not overlap at all.
 */
import { patientBounds, type Vec3 } from '../../contracts/montage';
import { describeGeometry } from '../reorient';
import { InputError } from '../errors';
import type { Affine } from '../volume';

export interface Grid {
  dims: Vec3;
  affine: Affine;
}

/** How far apart (mm) two grids' voxel centres may lie and still be one grid. */
export const SAME_GRID_MM = 1e-3;

/** Whether two grids put every voxel at the same place (same dims, affines within SAME_GRID_MM over the volume). */
export function sameGrid(a: Grid, b: Grid): boolean {
  if (a.dims.some((n, k) => n !== b.dims[k])) return false;
  for (let r = 0; r < 3; r++) {
    if (Math.abs(a.affine[r]![3]! - b.affine[r]![3]!) > SAME_GRID_MM) return false;
    for (let c = 0; c < 3; c++) {
      // The difference of one column, summed over the grid's extent along it.
      if (Math.abs(a.affine[r]![c]! - b.affine[r]![c]!) * Math.max(1, a.dims[c]! - 1) > SAME_GRID_MM) return false;
    }
  }
  return true;
}

/** A point (w = 1) or a direction (w = 0) through an affine. */
export function throughAffine(m: Affine, v: readonly number[], w = 1): [number, number, number] {
  return [0, 1, 2].map((r) => m[r]![0]! * v[0]! + m[r]![1]! * v[1]! + m[r]![2]! * v[2]! + m[r]![3]! * w) as [number, number, number];
}

/** The inverse of an affine (voxel → mm) as mm → voxel, in float64. */
export function invertAffine(m: Affine): Affine {
  const [a, b, c] = [m[0]!, m[1]!, m[2]!];
  const cof = [
    [b[1]! * c[2]! - b[2]! * c[1]!, a[2]! * c[1]! - a[1]! * c[2]!, a[1]! * b[2]! - a[2]! * b[1]!],
    [b[2]! * c[0]! - b[0]! * c[2]!, a[0]! * c[2]! - a[2]! * c[0]!, a[2]! * b[0]! - a[0]! * b[2]!],
    [b[0]! * c[1]! - b[1]! * c[0]!, a[1]! * c[0]! - a[0]! * c[1]!, a[0]! * b[1]! - a[1]! * b[0]!],
  ];
  const det = a[0]! * cof[0]![0]! + a[1]! * cof[1]![0]! + a[2]! * cof[2]![0]!;
  if (!(Math.abs(det) > 1e-12)) throw new InputError("the label map's orientation is degenerate");
  const inv = cof.map((row) => row.map((v) => v / det));
  const t = [m[0]![3]!, m[1]![3]!, m[2]![3]!];
  return [
    [...inv[0]!, -(inv[0]![0]! * t[0]! + inv[0]![1]! * t[1]! + inv[0]![2]! * t[2]!)],
    [...inv[1]!, -(inv[1]![0]! * t[0]! + inv[1]![1]! * t[1]! + inv[1]![2]! * t[2]!)],
    [...inv[2]!, -(inv[2]![0]! * t[0]! + inv[2]![1]! * t[1]! + inv[2]![2]! * t[2]!)],
    [0, 0, 0, 1],
  ];
}

/** a × b for affines (apply b, then a). */
export function composeAffine(a: Affine, b: Affine): Affine {
  const out = [0, 1, 2, 3].map((r) => [0, 1, 2, 3].map((c) => [0, 1, 2, 3].reduce((s, k) => s + a[r]![k]! * b[k]![c]!, 0)));
  return out as Affine;
}

/** The RAS box (outer faces) of a grid, for messages (the contract's patientBounds). */
function describeBox(grid: Grid): string {
  const { min, max } = patientBounds({ dims: grid.dims, ...describeGeometry(grid.affine) });
  return [0, 1, 2].map((r) => `${'RAS'[r]} ${min[r]!.toFixed(1)}..${max[r]!.toFixed(1)}`).join(', ');
}

/**
 * The codes of a label grid sampled at every voxel centre of the study's grid (nearest voxel;
 * 0 outside the label map). Refuses when no study voxel falls inside the label map.
 */
export function resampleNearest(
  codes: Uint8Array | Uint16Array,
  from: Grid,
  to: Grid,
): { codes: Uint8Array | Uint16Array; inside: number } {
  const m = composeAffine(invertAffine(from.affine), to.affine);
  const [nx, ny, nz] = to.dims;
  const [fx, fy, fz] = from.dims;
  const out = new (codes.constructor as new (n: number) => Uint8Array | Uint16Array)(nx * ny * nz);
  let inside = 0;
  let o = 0;
  for (let k = 0; k < nz; k++) {
    for (let j = 0; j < ny; j++) {
      // Along a row only i changes: start and step in the label map's index space.
      let x = m[0]![1]! * j + m[0]![2]! * k + m[0]![3]!;
      let y = m[1]![1]! * j + m[1]![2]! * k + m[1]![3]!;
      let z = m[2]![1]! * j + m[2]![2]! * k + m[2]![3]!;
      for (let i = 0; i < nx; i++, o++, x += m[0]![0]!, y += m[1]![0]!, z += m[2]![0]!) {
        const a = Math.round(x);
        const b = Math.round(y);
        const c = Math.round(z);
        if (a < 0 || b < 0 || c < 0 || a >= fx || b >= fy || c >= fz) continue;
        inside++;
        out[o] = codes[a + fx * (b + fy * c)]!;
      }
    }
  }
  if (inside === 0) {
    throw new InputError(`the label map does not overlap the study: it covers ${describeBox(from)} mm, the study ${describeBox(to)} mm`);
  }
  return { codes: out, inside };
}
