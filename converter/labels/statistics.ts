/**
 * What each segment measures, on the study's full-resolution grid: voxel count, volume in mL,
 * RAS centroid and box, and the mean and standard deviation of the study's physical values inside
 * (from the source study's stored values: an 8-bit montage keeps only windowed codes).
 */
import type { Vec3 } from '../../contracts/montage';
import { determinant, type Affine, type VoxelArray } from '../volume';

export interface SegmentMeasure {
  voxels: number;
  volumeMl: number;
  centroidRas: Vec3 | null;
  box: { min: Vec3; max: Vec3 } | null;
  mean: number | null;
  sd: number | null;
}

/** The study's values, when there is a study (without one, mean and SD are null). */
export interface StudyValues {
  data: VoxelArray;
  slope: number;
  intercept: number;
}

const mm = (affine: Affine, ijk: readonly number[]): Vec3 =>
  [0, 1, 2].map((r) => affine[r]![3]! + affine[r]![0]! * ijk[0]! + affine[r]![1]! * ijk[1]! + affine[r]![2]! * ijk[2]!) as Vec3;

/** The volume of one voxel in mL (the determinant of the affine's 3×3 part, mm³ / 1000). */
export function voxelMl(affine: Affine): number {
  return Math.abs(determinant(affine)) / 1000;
}

/**
 * One pass over the codes: per code 1..count, its voxels, centroid, box, and (with the study's
 * values) mean and SD. Sums are float64, values shifted by the first one seen so that the
 * variance of large, close values keeps its digits.
 */
export function measureSegments(
  codes: Uint8Array | Uint16Array,
  dims: Vec3,
  affine: Affine,
  count: number,
  study: StudyValues | null,
): SegmentMeasure[] {
  const n = count + 1;
  const voxels = new Float64Array(n);
  const sum = [new Float64Array(n), new Float64Array(n), new Float64Array(n)];
  const lo = [0, 1, 2].map(() => new Float64Array(n).fill(Infinity));
  const hi = [0, 1, 2].map(() => new Float64Array(n).fill(-Infinity));
  const vSum = new Float64Array(n);
  const vSq = new Float64Array(n);
  const shift = new Float64Array(n).fill(Number.NaN);
  const [nx, ny, nz] = dims;
  const rows = [affine[0]!, affine[1]!, affine[2]!];
  // Half a voxel's reach along each world axis: centres to outer faces.
  const reach = rows.map((row) => (Math.abs(row[0]!) + Math.abs(row[1]!) + Math.abs(row[2]!)) / 2);
  let o = 0;
  for (let k = 0; k < nz; k++) {
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++, o++) {
        const c = codes[o]!;
        if (c === 0) continue;
        voxels[c]!++;
        sum[0]![c]! += i;
        sum[1]![c]! += j;
        sum[2]![c]! += k;
        for (let r = 0; r < 3; r++) {
          // The voxel centre along world axis r (the box is tight in patient space, for oblique grids too).
          const p = rows[r]![0]! * i + rows[r]![1]! * j + rows[r]![2]! * k;
          if (p < lo[r]![c]!) lo[r]![c] = p;
          if (p > hi[r]![c]!) hi[r]![c] = p;
        }
        if (study) {
          const v = study.data[o]!;
          if (Number.isNaN(shift[c]!)) shift[c] = v;
          const d = v - shift[c]!;
          vSum[c]! += d;
          vSq[c]! += d * d;
        }
      }
    }
  }
  const ml = voxelMl(affine);
  const out: SegmentMeasure[] = [];
  for (let c = 1; c < n; c++) {
    const count = voxels[c]!;
    if (count === 0) {
      out.push({ voxels: 0, volumeMl: 0, centroidRas: null, box: null, mean: null, sd: null });
      continue;
    }
    const centroid = mm(
      affine,
      [0, 1, 2].map((a) => sum[a]![c]! / count),
    );
    const box = {
      min: [0, 1, 2].map((r) => lo[r]![c]! + rows[r]![3]! - reach[r]!) as Vec3,
      max: [0, 1, 2].map((r) => hi[r]![c]! + rows[r]![3]! + reach[r]!) as Vec3,
    };
    let mean: number | null = null;
    let sd: number | null = null;
    if (study) {
      const m = vSum[c]! / count;
      // The sample SD (n − 1), as the viewer's region statistics give it.
      const variance = count > 1 ? Math.max(0, (vSq[c]! - count * m * m) / (count - 1)) : 0;
      const scale = Math.abs(study.slope);
      mean = (shift[c]! + m) * study.slope + study.intercept;
      sd = Math.sqrt(variance) * scale;
    }
    out.push({ voxels: count, volumeMl: count * ml, centroidRas: centroid, box, mean, sd });
  }
  return out;
}
