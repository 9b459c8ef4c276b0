import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../../contracts/montage';
import {
  FITTED,
  patientToScreen,
  planeAxes,
  sliceFrame,
  STANDARD_PLANES,
  turnPlanes,
  voxelToPatient,
  type SlicePlane,
} from '../../../site/src/raycaster/slice-geometry';
import { sliceReference } from '../../../site/src/raycaster/slice-reference';
import { combineThick, MAX_THICK_HALF, thickSamples, thickStepTexture } from '../../../site/src/raycaster/thick-slice';
import { syntheticVolume } from '../../../site/src/raycaster/volume-data';

const dims: Vec3 = [20, 18, 12];
const spacing: Vec3 = [0.9, 1.1, 2.2];
const geometry = {
  dims,
  spacing,
  axes: [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ] as [Vec3, Vec3, Vec3],
  origin: [0, 0, 0] as Vec3,
};
/** A code for every voxel that differs along every axis, so the maximum along one is never a neighbour's. */
const codeOf = (x: number, y: number, z: number) => (x * 7 + y * 13 + ((z * 29) % 11) * 17 + ((x * y * z) % 23)) % 250;

describe('thick slices', () => {
  it('sample one voxel apart along the axis nearest the normal, spanning at most the thickness', () => {
    const axial = { plane: 'axial' as const };
    expect(thickSamples(geometry, axial, 0)).toEqual({ stepMm: 2.2, half: 0 });
    expect(thickSamples(geometry, axial, 4.39)).toEqual({ stepMm: 2.2, half: 0 });
    expect(thickSamples(geometry, axial, 4.4)).toEqual({ stepMm: 2.2, half: 1 });
    expect(thickSamples(geometry, axial, 20)).toEqual({ stepMm: 2.2, half: 4 });
    expect(thickSamples(geometry, { plane: 'sagittal' }, 20)).toEqual({ stepMm: 0.9, half: 11 });
    expect(thickSamples(geometry, axial, 1e6).half).toBe(MAX_THICK_HALF);
    for (const bad of [Number.NaN, -5, Number.POSITIVE_INFINITY]) expect(thickSamples(geometry, axial, bad).half).toBe(0);
  });

  it('on a turned plane, sample along its turned normal, one voxel of the axis nearest it', () => {
    // The axial plane tilted 60° about R-L: its normal is nearer anterior-posterior (y, 1.1 mm) than S (z, 2.2 mm).
    const tilted = turnPlanes(STANDARD_PLANES, [1, 0, 0], Math.PI / 3);
    const axes = planeAxes('axial', tilted);
    expect(thickSamples(geometry, { plane: 'axial', axes }, 20)).toEqual({ stepMm: 1.1, half: 9 });
    const slight = planeAxes('axial', turnPlanes(STANDARD_PLANES, [1, 0, 0], Math.PI / 9));
    expect(thickSamples(geometry, { plane: 'axial', axes: slight }, 20)).toEqual({ stepMm: 2.2, half: 4 });
    const frame = sliceFrame(geometry, 'axial', voxelToPatient(geometry, [10, 9, 6]), FITTED, 64, 64, tilted);
    const step = thickStepTexture(geometry, frame, 1.1);
    const mm = step.map((t, k) => t * dims[k]! * spacing[k]!);
    for (let k = 0; k < 3; k++) expect(mm[k]).toBeCloseTo(axes.normal[k]! * 1.1, 12);
  });

  it('step one voxel along the normal in texture space', () => {
    const frame = sliceFrame(geometry, 'coronal', voxelToPatient(geometry, [10, 9, 6]), FITTED, 64, 64);
    const step = thickStepTexture(geometry, frame, 1.1);
    expect(step[0]).toBeCloseTo(0, 12);
    expect(Math.abs(step[1])).toBeCloseTo(1 / dims[1], 12);
    expect(step[2]).toBeCloseTo(0, 12);
  });

  it('combine by maximum, minimum or mean, and give nothing for no samples', () => {
    expect(combineThick('mip', [3, 9, 1])).toBe(9);
    expect(combineThick('minip', [3, 9, 1])).toBe(1);
    expect(combineThick('average', [3, 9, 1])).toBeCloseTo(13 / 3, 12);
    expect(combineThick('mip', [])).toBeNull();
  });

  // The reference against brute force: the pixel at a voxel's centre shows the max, min and mean of
  // the stored codes of the voxels along the normal within the thickness (those inside the volume).
  for (const [plane, axis] of [
    ['axial', 2],
    ['coronal', 1],
    ['sagittal', 0],
  ] as Array<[SlicePlane, number]>) {
    it(`${plane}: the CPU reference's MIP, MinIP and mean are those of the voxels through the slab`, () => {
      const volume = { ...syntheticVolume(dims, spacing, 255, codeOf), origin: geometry.origin };
      const crosshair: Vec3 = [9, 8, 2];
      const frame = sliceFrame(geometry, plane, voxelToPatient(geometry, crosshair), FITTED, 96, 80);
      const mm = 5 * spacing[axis]!;
      const { half } = thickSamples(geometry, frame, mm);
      expect(half).toBe(2);
      for (const mode of ['mip', 'minip', 'average'] as const) {
        const { pixels } = sliceReference(
          volume,
          { min: 0, max: 1 },
          { frame, window: [0, 1], nearest: true, raw: true, thick: { mm, mode } },
          96,
          80,
        );
        for (const probe of [
          [3, 4, 2],
          [15, 12, 2],
          [9, 8, 2],
        ] as Vec3[]) {
          const voxel = probe.map((c, a) => (a === axis ? crosshair[a]! : c)) as Vec3;
          const { x, y } = patientToScreen(frame, voxelToPatient(geometry, voxel));
          const row = 80 - 1 - Math.floor(y);
          const shown = pixels[4 * (row * 96 + Math.floor(x))]!;
          const codes: number[] = [];
          for (let d = -half; d <= half; d++) {
            const v = [...voxel] as Vec3;
            v[axis] = voxel[axis]! + d;
            if (v[axis]! >= 0 && v[axis]! < dims[axis]!) codes.push(codeOf(v[0], v[1], v[2]));
          }
          const expected =
            mode === 'mip'
              ? Math.max(...codes)
              : mode === 'minip'
                ? Math.min(...codes)
                : Math.round(codes.reduce((a, b) => a + b) / codes.length);
          expect(shown, `${mode} at ${voxel.join(',')}`).toBe(expected);
        }
      }
    });
  }
});
