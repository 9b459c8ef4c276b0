import { describe, expect, it } from 'vitest';
import { vec4 } from 'gl-matrix';
import type { Vec3 } from '../../../contracts/montage';
import {
  angleAbout,
  axisAlong,
  centredOrigin,
  crossLines,
  clampToVolume,
  clipToTexture,
  edgeLetters,
  FITTED,
  letterOf,
  nearestVoxel,
  normalAxis,
  PLANE_AXES,
  planeAxes,
  patientToScreen,
  patientToVoxel,
  planeOutline,
  scaleBar,
  screenToPatient,
  sliceFrame,
  sliceIndex,
  SLICE_PLANES,
  STANDARD_PLANES,
  stepCrosshair,
  turnPlanes,
  volumeCentre,
  voxelToPatient,
  type PatientGeometry,
  type PlaneRotation,
} from '../../../site/src/raycaster/slice-geometry';

// Stored in a non-RAS order: voxel x runs to the patient's left, y to superior, z to anterior (an
// LSA volume), anisotropic, with an origin away from zero.
const lsa: PatientGeometry = {
  dims: [40, 30, 20],
  spacing: [0.8, 1.5, 3],
  axes: [
    [-1, 0, 0],
    [0, 0, 1],
    [0, 1, 0],
  ],
  origin: [10, -20, 5],
};
const ras: PatientGeometry = {
  dims: [64, 64, 32],
  spacing: [1, 1, 2],
  axes: [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ],
  origin: [-31.5, -31.5, -31],
};

describe('orientation', () => {
  it('draws the radiological convention: axial R left, A up; coronal R left, S up; sagittal A left, S up', () => {
    expect(edgeLetters('axial')).toEqual({ left: 'R', right: 'L', top: 'A', bottom: 'P' });
    expect(edgeLetters('coronal')).toEqual({ left: 'R', right: 'L', top: 'S', bottom: 'I' });
    expect(edgeLetters('sagittal')).toEqual({ left: 'A', right: 'P', top: 'S', bottom: 'I' });
  });

  it('names the patient direction a vector points to most', () => {
    expect(letterOf([0.9, 0.1, 0])).toBe('R');
    expect(letterOf([-0.2, -0.9, 0.3])).toBe('P');
    expect(letterOf([0.1, 0.2, -0.7])).toBe('I');
  });

  it('puts a point on the patient’s right on the left of the axial and coronal views, and an anterior one on the sagittal’s left', () => {
    const centre = volumeCentre(lsa);
    for (const plane of ['axial', 'coronal'] as const) {
      const f = sliceFrame(lsa, plane, centre, FITTED, 400, 300);
      expect(patientToScreen(f, [centre[0] + 10, centre[1], centre[2]]).x).toBeLessThan(200);
    }
    const axial = sliceFrame(lsa, 'axial', centre, FITTED, 400, 300);
    expect(patientToScreen(axial, [centre[0], centre[1] + 10, centre[2]]).y).toBeLessThan(150);
    const sagittal = sliceFrame(lsa, 'sagittal', centre, FITTED, 400, 300);
    expect(patientToScreen(sagittal, [centre[0], centre[1] + 10, centre[2]]).x).toBeLessThan(200);
    expect(patientToScreen(sagittal, [centre[0], centre[1], centre[2] + 10]).y).toBeLessThan(150);
  });
});

describe('patient and voxel coordinates', () => {
  it('places voxel centres from the origin along the axes, and back', () => {
    expect(voxelToPatient(lsa, [0, 0, 0])).toEqual([10, -20, 5]);
    expect(voxelToPatient(lsa, [1, 2, 3])).toEqual([10 - 0.8, -20 + 9, 5 + 3]);
    const p: Vec3 = [3.3, -7.25, 20.5];
    const back = voxelToPatient(lsa, patientToVoxel(lsa, p));
    for (let a = 0; a < 3; a++) expect(back[a]).toBeCloseTo(p[a]!, 9);
  });

  it('finds the nearest voxel, or none outside', () => {
    expect(nearestVoxel(lsa, voxelToPatient(lsa, [5.4, 7.6, 2.2]))).toEqual([5, 8, 2]);
    expect(nearestVoxel(lsa, voxelToPatient(lsa, [-0.6, 0, 0]))).toBeNull();
    expect(nearestVoxel(lsa, voxelToPatient(lsa, [39.4, 29.4, 19.4]))).toEqual([39, 29, 19]);
  });

  it('gives a point inside the volume back bit for bit', () => {
    const p: Vec3 = [3.3000000000000003, -7.123456789012345, 20.5];
    expect(clampToVolume(lsa, p)).toBe(p);
  });

  it('keeps the crosshair on the outermost voxel centres', () => {
    expect(patientToVoxel(lsa, clampToVolume(lsa, voxelToPatient(lsa, [-5, 12, 99]))).map((v) => Math.round(v * 1e9) / 1e9)).toEqual([
      0, 12, 19,
    ]);
  });

  it('centres a volume that has no origin of its own', () => {
    const g = { dims: lsa.dims, spacing: lsa.spacing, axes: lsa.axes };
    const centre = volumeCentre({ ...g, origin: centredOrigin(g) });
    for (const c of centre) expect(Math.abs(c)).toBeLessThan(1e-9);
  });
});

describe('slice frames', () => {
  it('fits the volume with square millimetre pixels whatever the spacing', () => {
    // The axial view of the LSA volume shows x (32 mm, patient R-L) by z (60 mm, A-P).
    const f = sliceFrame(lsa, 'axial', volumeCentre(lsa), FITTED, 400, 300);
    expect(f.mmPerPixel).toBeCloseTo(Math.max(32 / 400, 60 / 300), 12);
    // A 10 mm step right and a 10 mm step up are the same number of pixels.
    const c = volumeCentre(lsa);
    const o = patientToScreen(f, c);
    expect(Math.abs(patientToScreen(f, [c[0] - 10, c[1], c[2]]).x - o.x)).toBeCloseTo(
      Math.abs(patientToScreen(f, [c[0], c[1] + 10, c[2]]).y - o.y),
      9,
    );
  });

  it('maps a pixel to patient space and back, on the plane through the crosshair', () => {
    const crosshair = voxelToPatient(lsa, [12, 9, 4]);
    for (const plane of ['axial', 'coronal', 'sagittal'] as const) {
      const f = sliceFrame(lsa, plane, crosshair, { zoom: 1.7, pan: [3, -4] }, 320, 240);
      const p = screenToPatient(f, 101.5, 77.25);
      const back = patientToScreen(f, p);
      expect(back.x).toBeCloseTo(101.5, 9);
      expect(back.y).toBeCloseTo(77.25, 9);
      expect(back.depth).toBeCloseTo(0, 9);
      expect(patientToScreen(f, crosshair).depth).toBeCloseTo(0, 9);
    }
  });

  it('gives the shader texture coordinates that agree with the pixel → patient → voxel map', () => {
    const crosshair = voxelToPatient(lsa, [20, 15, 10]);
    for (const plane of ['axial', 'coronal', 'sagittal'] as const) {
      const f = sliceFrame(lsa, plane, crosshair, FITTED, 200, 100);
      const m = clipToTexture(lsa, f);
      for (const [x, y] of [
        [10.5, 20.5],
        [150.5, 80.5],
        [100, 50],
      ] as const) {
        const clip = vec4.transformMat4(vec4.create(), [(x / 200) * 2 - 1, 1 - (y / 100) * 2, 0, 1], m);
        const v = patientToVoxel(lsa, screenToPatient(f, x, y));
        for (let a = 0; a < 3; a++) expect(clip[a]).toBeCloseTo((v[a]! + 0.5) / lsa.dims[a]!, 6);
      }
    }
  });

  it('steps one voxel of the axis most aligned with the view’s normal, and counts slices on it', () => {
    expect(normalAxis(lsa, 'axial')).toEqual({ axis: 1, stepMm: 1.5 });
    expect(normalAxis(lsa, 'coronal')).toEqual({ axis: 2, stepMm: 3 });
    expect(normalAxis(lsa, 'sagittal')).toEqual({ axis: 0, stepMm: 0.8 });
    const start = voxelToPatient(lsa, [10, 10, 10]);
    const up = stepCrosshair(lsa, 'axial', start, 1);
    expect(up[2] - start[2]).toBeCloseTo(1.5, 12);
    expect(sliceIndex(lsa, 'axial', up)).toEqual({ index: 11, count: 30 });
    expect(sliceIndex(lsa, 'coronal', stepCrosshair(lsa, 'coronal', start, -10))).toEqual({ index: 0, count: 20 });
    expect(sliceIndex(ras, 'axial', volumeCentre(ras)).count).toBe(32);
  });

  it('chooses a round scale bar near a fifth of the width', () => {
    expect(scaleBar(0.5, 400)).toEqual({ mm: 20, pixels: 40 });
    expect(scaleBar(0.12, 500)).toEqual({ mm: 10, pixels: 10 / 0.12 });
    const bar = scaleBar(1.3, 300);
    expect([1, 2, 5].some((m) => Number.isInteger(Math.log10(bar.mm / m)))).toBe(true);
    expect(bar.pixels).toBeLessThanOrEqual(60);
  });
});

describe('the planes drawn in the 3D view', () => {
  it('cuts the voxel box in a rectangle through the crosshair, for each plane', () => {
    const crosshair = voxelToPatient(ras, [10, 20, 5]);
    const axial = planeOutline(ras, 'axial', crosshair);
    expect(axial).toHaveLength(4);
    for (const p of axial) expect(p[2]).toBeCloseTo(crosshair[2], 9);
    const xs = axial.map((p) => p[0]);
    expect(Math.max(...xs) - Math.min(...xs)).toBeCloseTo(64, 9);
    const sagittal = planeOutline(ras, 'sagittal', crosshair);
    const zs = sagittal.map((p) => p[2]);
    expect(Math.max(...zs) - Math.min(...zs)).toBeCloseTo(64, 9);
    for (const p of sagittal) expect(p[0]).toBeCloseTo(crosshair[0], 9);
  });

  it('is empty for a plane outside the volume, and a polygon for an oblique volume', () => {
    expect(planeOutline(ras, 'axial', [0, 0, 500])).toEqual([]);
    const c = Math.SQRT1_2;
    const oblique: PatientGeometry = {
      ...ras,
      axes: [
        [c, c, 0],
        [-c, c, 0],
        [0, 0, 1],
      ],
    };
    const outline = planeOutline(oblique, 'coronal', volumeCentre(oblique));
    expect(outline.length).toBeGreaterThanOrEqual(4);
    for (const p of outline) expect(p[1]).toBeCloseTo(volumeCentre(oblique)[1], 9);
  });
});

describe('oblique planes', () => {
  const deg = Math.PI / 180;
  const dot = (a: readonly number[], b: readonly number[]) => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;
  const cross = (a: readonly number[], b: readonly number[]) => [
    a[1]! * b[2]! - a[2]! * b[1]!,
    a[2]! * b[0]! - a[0]! * b[2]!,
    a[0]! * b[1]! - a[1]! * b[0]!,
  ];
  /** A double-oblique set: turned 25° about S in the axial view, then 40° about the turned coronal normal. */
  const doubleOblique = (): PlaneRotation => {
    const once = turnPlanes(STANDARD_PLANES, [0, 0, 1], 25 * deg);
    return turnPlanes(once, planeAxes('coronal', once).normal, 40 * deg);
  };

  it('gives the standard planes back exactly, and for any rotation orthonormal axes with the standard handedness', () => {
    for (const plane of SLICE_PLANES) expect(planeAxes(plane, STANDARD_PLANES)).toBe(PLANE_AXES[plane]);
    const rotation = doubleOblique();
    const normals = SLICE_PLANES.map((plane) => planeAxes(plane, rotation).normal);
    for (const plane of SLICE_PLANES) {
      const { right, up, normal } = planeAxes(plane, rotation);
      for (const v of [right, up, normal]) expect(Math.hypot(...v)).toBeCloseTo(1, 12);
      expect(dot(right, up)).toBeCloseTo(0, 12);
      expect(dot(up, normal)).toBeCloseTo(0, 12);
      const standard = PLANE_AXES[plane];
      expect(Math.sign(dot(cross(right, up), normal))).toBe(Math.sign(dot(cross(standard.right, standard.up), standard.normal)));
    }
    // The three planes stay perpendicular.
    expect(dot(normals[0]!, normals[1]!)).toBeCloseTo(0, 12);
    expect(dot(normals[0]!, normals[2]!)).toBeCloseTo(0, 12);
    expect(dot(normals[1]!, normals[2]!)).toBeCloseTo(0, 12);
  });

  it('turning the planes in a view leaves that view as it is and turns the other two by the angle, about the crosshair', () => {
    const rotation = turnPlanes(STANDARD_PLANES, [0, 0, 1], 30 * deg);
    const axial = planeAxes('axial', rotation);
    for (const k of [0, 1, 2]) {
      expect(axial.right[k]).toBeCloseTo(PLANE_AXES.axial.right[k]!, 12);
      expect(axial.up[k]).toBeCloseTo(PLANE_AXES.axial.up[k]!, 12);
    }
    for (const plane of ['coronal', 'sagittal'] as const) {
      const turned = planeAxes(plane, rotation).normal;
      expect(angleAbout([0, 0, 1], PLANE_AXES[plane].normal, turned)).toBeCloseTo(30 * deg, 12);
    }
    // The lines of the other planes in the axial view turn 30° on the screen and stay perpendicular.
    const before = crossLines('axial');
    const after = crossLines('axial', rotation);
    expect(before.map((l) => [l.plane, Math.abs(l.dx), Math.abs(l.dy)])).toEqual([
      ['coronal', 1, 0],
      ['sagittal', 0, 1],
    ]);
    for (const k of [0, 1]) {
      const a = before[k]!;
      const b = after[k]!;
      expect(Math.acos(Math.min(1, Math.abs(a.dx * b.dx + a.dy * b.dy))) / deg).toBeCloseTo(30, 9);
    }
    expect(after[0]!.dx * after[1]!.dx + after[0]!.dy * after[1]!.dy).toBeCloseTo(0, 12);
    // A step in the turned coronal view moves along its turned normal, one voxel of the axis nearest it.
    const start = volumeCentre(ras);
    const step = stepCrosshair(ras, 'coronal', start, 2, rotation);
    const normal = planeAxes('coronal', rotation).normal;
    const moved = [0, 1, 2].map((k) => step[k]! - start[k]!);
    expect(Math.hypot(...moved)).toBeCloseTo(2 * axisAlong(ras, normal).stepMm, 12);
    expect(dot(moved, normal)).toBeCloseTo(Math.hypot(...moved), 12);
  });

  it('round-trips patient ↔ screen ↔ voxel in float64 on a double-oblique plane, and the shader’s matrix agrees', () => {
    const rotation = doubleOblique();
    const crosshair = voxelToPatient(lsa, [12.25, 9.5, 4.75]);
    for (const plane of SLICE_PLANES) {
      const f = sliceFrame(lsa, plane, crosshair, { zoom: 1.7, pan: [3, -4] }, 320, 240, rotation);
      expect(patientToScreen(f, crosshair).depth).toBeCloseTo(0, 10);
      for (const [x, y] of [
        [101.5, 77.25],
        [0, 0],
        [319.75, 12.5],
      ] as const) {
        const p = screenToPatient(f, x, y);
        const back = patientToScreen(f, p);
        expect(Math.abs(back.x - x)).toBeLessThan(1e-9);
        expect(Math.abs(back.y - y)).toBeLessThan(1e-9);
        expect(Math.abs(back.depth)).toBeLessThan(1e-9);
        const v = patientToVoxel(lsa, p);
        const again = voxelToPatient(lsa, v);
        for (let k = 0; k < 3; k++) expect(Math.abs(again[k]! - p[k]!)).toBeLessThan(1e-9);
        const clip = vec4.transformMat4(vec4.create(), [(x / 320) * 2 - 1, 1 - (y / 240) * 2, 0, 1], clipToTexture(lsa, f));
        for (let a = 0; a < 3; a++) expect(clip[a]).toBeCloseTo((v[a]! + 0.5) / lsa.dims[a]!, 5);
      }
    }
  });

  it('puts at each edge the letter of the patient axis nearest it as the plane turns', () => {
    const at = (degrees: number) => turnPlanes(STANDARD_PLANES, [0, 0, 1], degrees * deg);
    // The coronal plane turned about S: its screen right goes from the patient's left towards posterior.
    expect(edgeLetters('coronal', at(30))).toEqual({ left: 'R', right: 'L', top: 'S', bottom: 'I' });
    expect(edgeLetters('coronal', at(60))).toEqual({ left: 'A', right: 'P', top: 'S', bottom: 'I' });
    expect(edgeLetters('coronal', at(-60))).toEqual({ left: 'P', right: 'A', top: 'S', bottom: 'I' });
    // The axial view's own letters do not move when its planes turn about its normal.
    expect(edgeLetters('axial', at(60))).toEqual(edgeLetters('axial'));
    // Tilting the axial plane 70° about R-L brings its top edge to superior.
    const tilted = turnPlanes(STANDARD_PLANES, [1, 0, 0], 70 * deg);
    expect(edgeLetters('axial', tilted).top).toBe('S');
    expect(letterOf(planeAxes('axial', tilted).normal)).toBe('P');
  });

  it('outlines a turned plane in the 3D view: every corner on it, through the crosshair', () => {
    const rotation = doubleOblique();
    const crosshair = voxelToPatient(ras, [30, 28, 16]);
    for (const plane of SLICE_PLANES) {
      const { normal } = planeAxes(plane, rotation);
      const outline = planeOutline(ras, plane, crosshair, rotation);
      expect(outline.length).toBeGreaterThanOrEqual(3);
      for (const p of outline) expect(dot(p, normal)).toBeCloseTo(dot(crosshair, normal), 9);
    }
  });
});
