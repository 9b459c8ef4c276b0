import { describe, expect, it } from 'vitest';
import {
  describeMark,
  ellipseAxes,
  insideRegion,
  onSlice,
  regionArea,
  regionStats,
  rulerLength,
  sliceThickness,
  type StatsVolume,
} from '../../../site/src/viewer/marks-model';
import { STANDARD_PLANES, turnPlanes, voxelToPatient } from '../../../site/src/raycaster/slice-geometry';
import { arrayReader } from '../../../site/src/raycaster/volume-data';

/** A 10 × 8 × 6 CT of 0.5 × 0.8 × 2.5 mm voxels whose stored code is 100·k + 10·j + i (values: code − 1024 HU). */
function volume(
  axes: StatsVolume['axes'] = [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ],
): StatsVolume {
  const dims: [number, number, number] = [10, 8, 6];
  const codes = new Uint16Array(10 * 8 * 6);
  for (let k = 0; k < 6; k++) for (let j = 0; j < 8; j++) for (let i = 0; i < 10; i++) codes[i + 10 * (j + 8 * k)] = 100 * k + 10 * j + i;
  return {
    dims,
    spacing: [0.5, 0.8, 2.5],
    axes,
    origin: [-10, 20, 5],
    reader: arrayReader(codes, dims),
    sixteenBit: true,
    domain: { min: -1024, max: 65535 - 1024 },
  };
}

describe('marks in patient space', () => {
  it('measures rulers in millimetres, whatever the voxel spacing', () => {
    expect(rulerLength([0, 0, 0], [3, 4, 0])).toBe(5);
    const v = volume();
    // Two voxel centres 4 apart in i and 3 apart in k: 4 × 0.5 mm and 3 × 2.5 mm.
    expect(rulerLength(voxelToPatient(v, [1, 2, 1]), voxelToPatient(v, [5, 2, 4]))).toBeCloseTo(Math.hypot(2, 7.5), 12);
  });

  it('gives an ellipse its semi-axes in the plane and π·a·b, a polygon its shoelace area', () => {
    expect(ellipseAxes('axial', [0, 0, 0], [-3, 2, 0])).toEqual({ a: 3, b: 2 });
    expect(
      regionArea({
        kind: 'ellipse',
        plane: 'axial',
        points: [
          [0, 0, 0],
          [3, 2, 0],
        ],
      }),
    ).toBeCloseTo(6 * Math.PI, 12);
    // A right triangle of legs 4 (anterior) and 3 (superior) on a sagittal slice.
    expect(
      regionArea({
        kind: 'polygon',
        plane: 'sagittal',
        points: [
          [5, 0, 0],
          [5, 4, 0],
          [5, 0, 3],
        ],
      }),
    ).toBeCloseTo(6, 12);
    expect(
      regionArea({
        kind: 'ruler',
        plane: null,
        points: [
          [0, 0, 0],
          [1, 0, 0],
        ],
      }),
    ).toBe(0);
  });

  it('tells inside from outside, for ellipses and for concave polygons', () => {
    const ellipse = {
      kind: 'ellipse' as const,
      plane: 'coronal' as const,
      points: [
        [0, 0, 0],
        [4, 0, 1],
      ] as [number, number, number][],
    };
    expect(insideRegion(ellipse, [3.9, 0, 0])).toBe(true);
    expect(insideRegion(ellipse, [3, 0, 0.8])).toBe(false);
    // An L shape: the notch is outside.
    const l = {
      kind: 'polygon' as const,
      plane: 'axial' as const,
      points: [
        [0, 0, 0],
        [4, 0, 0],
        [4, 1, 0],
        [1, 1, 0],
        [1, 4, 0],
        [0, 4, 0],
      ] as [number, number, number][],
    };
    expect(insideRegion(l, [0.5, 3, 0])).toBe(true);
    expect(insideRegion(l, [3, 3, 0])).toBe(false);
  });

  it('shows a mark on the slices within half a slice thickness', () => {
    const v = volume();
    expect(sliceThickness(v, 'axial')).toBe(2.5);
    expect(sliceThickness(v, 'sagittal')).toBe(0.5);
    const point = { kind: 'point' as const, plane: null, points: [[0, 0, 10]] as [number, number, number][] };
    expect(onSlice(point, 'axial', [5, 5, 11.2], 2.5)).toBe(true);
    expect(onSlice(point, 'axial', [5, 5, 11.3], 2.5)).toBe(false);
    const ruler = {
      kind: 'ruler' as const,
      plane: null,
      points: [
        [0, 0, 0],
        [0, 0, 20],
      ] as [number, number, number][],
    };
    expect(onSlice(ruler, 'axial', [0, 0, 12], 2.5)).toBe(true);
    expect(onSlice(ruler, 'axial', [0, 0, 25], 2.5)).toBe(false);
    const region = {
      kind: 'ellipse' as const,
      plane: 'axial' as const,
      points: [
        [0, 0, 10],
        [2, 2, 10],
      ] as [number, number, number][],
    };
    expect(onSlice(region, 'coronal', [0, 0, 10], 2.5)).toBe(false);
    expect(onSlice(region, 'axial', [0, 0, 10], 2.5)).toBe(true);
    // On a turned axial plane (tilted 45° about R-L), a point is on the slice by its distance along the turned normal;
    // a region, which lies on a standard plane, is shown on none.
    const tilted = turnPlanes(STANDARD_PLANES, [1, 0, 0], Math.PI / 4);
    expect(onSlice(point, 'axial', [0, 0, 10 - 1.2 * Math.SQRT2], 2.5, tilted)).toBe(true);
    expect(onSlice(point, 'axial', [0, 0, 10 - 1.3 * Math.SQRT2], 2.5, tilted)).toBe(false);
    expect(onSlice(region, 'axial', [0, 0, 10], 2.5, tilted)).toBe(false);
  });

  it('computes region statistics over the stored codes, equal to a brute-force reference', () => {
    const v = volume();
    const centre = voxelToPatient(v, [4.5, 3.5, 2]);
    const mark = {
      kind: 'ellipse' as const,
      plane: 'axial' as const,
      points: [centre, [centre[0] + 1.6, centre[1] + 2.0, centre[2]]] as [number, number, number][],
    };
    const stats = regionStats(v, mark)!;
    // Brute force over every voxel of the volume.
    const values: number[] = [];
    for (let k = 0; k < 6; k++)
      for (let j = 0; j < 8; j++)
        for (let i = 0; i < 10; i++) {
          const p = voxelToPatient(v, [i, j, k]);
          if (Math.abs(p[2] - centre[2]) <= 1.25 && ((p[0] - centre[0]) / 1.6) ** 2 + ((p[1] - centre[1]) / 2.0) ** 2 <= 1)
            values.push(100 * k + 10 * j + i - 1024);
        }
    const mean = values.reduce((a, b) => a + b, 0) / values.length;
    const sd = Math.sqrt(values.reduce((a, b) => a + (b - mean) ** 2, 0) / (values.length - 1));
    expect(values.length).toBeGreaterThan(10);
    expect(stats.voxels).toBe(values.length);
    expect(stats.mean).toBeCloseTo(mean, 9);
    expect(stats.sd).toBeCloseTo(sd, 9);
    expect([stats.min, stats.max]).toEqual([Math.min(...values), Math.max(...values)]);
    expect(stats.area).toBeCloseTo(Math.PI * 1.6 * 2.0, 12);
    expect(stats.min).toBeGreaterThanOrEqual(200 - 1024);
    expect(stats.max).toBeLessThan(300 - 1024);
    // Nowhere near a voxel centre: no statistics.
    expect(
      regionStats(v, {
        ...mark,
        points: [
          [500, 500, 500],
          [501, 501, 500],
        ],
      }),
    ).toBeNull();
  });

  it('describes marks with their measure', () => {
    expect(
      describeMark({
        kind: 'ruler',
        plane: null,
        label: 'Lesion',
        points: [
          [0, 0, 0],
          [3, 4, 0],
        ],
      }),
    ).toBe('Ruler · “Lesion” · 5.0 mm');
    expect(describeMark({ kind: 'point', plane: null, label: '', points: [[0, 0, 0]] })).toBe('Point');
  });
});
