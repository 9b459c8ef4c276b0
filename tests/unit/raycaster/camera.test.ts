import { describe, expect, it } from 'vitest';
import { mat4, vec4 } from 'gl-matrix';
import {
  boxInDepthRange,
  cameraMatrices,
  centreOn,
  clipToObject,
  fitToBox,
  orbit,
  projectWorld,
  screenBounds,
  standardView,
  zoomBy,
  type VolumeGeometry,
} from '../../../site/src/raycaster/camera';

const geometry: VolumeGeometry = {
  dims: [100, 120, 80],
  spacing: [1, 1, 2],
  axes: [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ],
};
const R: [number, number, number] = [40, 0, 0];
const A: [number, number, number] = [0, 40, 0];
const S: [number, number, number] = [0, 0, 40];

describe('standard views', () => {
  it('anterior: superior up and the patient’s right on the screen’s left, as when facing the patient', () => {
    const cam = standardView('anterior');
    expect(projectWorld(cam, geometry, 1, R)[0]).toBeLessThan(0);
    expect(projectWorld(cam, geometry, 1, S)[1]).toBeGreaterThan(0);
  });

  it('posterior: superior up and the patient’s right on the right', () => {
    const cam = standardView('posterior');
    expect(projectWorld(cam, geometry, 1, R)[0]).toBeGreaterThan(0);
    expect(projectWorld(cam, geometry, 1, S)[1]).toBeGreaterThan(0);
  });

  it('left and right: superior up, anterior toward the side the patient faces', () => {
    expect(projectWorld(standardView('left'), geometry, 1, A)[0]).toBeLessThan(0);
    expect(projectWorld(standardView('right'), geometry, 1, A)[0]).toBeGreaterThan(0);
    for (const view of ['left', 'right'] as const) expect(projectWorld(standardView(view), geometry, 1, S)[1]).toBeGreaterThan(0);
  });

  it('inferior is the radiological axial view: anterior up, patient right on the left', () => {
    const cam = standardView('inferior');
    expect(projectWorld(cam, geometry, 1, A)[1]).toBeGreaterThan(0);
    expect(projectWorld(cam, geometry, 1, R)[0]).toBeLessThan(0);
    expect(projectWorld(standardView('superior'), geometry, 1, R)[0]).toBeGreaterThan(0);
  });

  it('follows the manifest’s axes: a volume stored with x toward the left still shows the right on the left', () => {
    const flipped: VolumeGeometry = {
      ...geometry,
      axes: [
        [-1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
      ],
    };
    expect(projectWorld(standardView('anterior'), flipped, 1, R)[0]).toBeLessThan(0);
  });
});

describe('fitting and moving', () => {
  it('fits the whole volume in the viewport for both projections and any aspect', () => {
    for (const projection of ['perspective', 'orthographic'] as const)
      for (const aspect of [0.5, 1, 2]) {
        const cam = standardView('anterior', projection);
        for (const corner of [
          [-50, -60, -80],
          [50, 60, 80],
          [-50, 60, -80],
        ] as const) {
          const [x, y] = projectWorld(cam, geometry, aspect, [...corner]);
          expect(Math.abs(x)).toBeLessThanOrEqual(1);
          expect(Math.abs(y)).toBeLessThanOrEqual(1);
        }
      }
  });

  it('orbits around the volume keeping its distance, and zooms within limits', () => {
    const cam = standardView('anterior');
    const before = cameraMatrices(cam, geometry, 1).eye;
    const after = cameraMatrices(orbit(cam, Math.PI / 2, 0), geometry, 1).eye;
    expect(Math.hypot(...after) / Math.hypot(...before)).toBeCloseTo(1, 5);
    expect(Math.abs(after[1]) / Math.hypot(...before)).toBeLessThan(1e-5);
    expect(zoomBy(cam, 1000).zoom).toBe(20);
    expect(zoomBy(cam, 0.0001).zoom).toBe(0.2);
  });
});

describe('screen bounds', () => {
  const geometry = {
    dims: [40, 20, 10] as [number, number, number],
    spacing: [1, 1, 1] as [number, number, number],
    axes: [
      [1, 0, 0],
      [0, 1, 0],
      [0, 0, 1],
    ] as [[number, number, number], [number, number, number], [number, number, number]],
  };
  it('contain the projection of every point of the box, and a smaller box gives a smaller rectangle', () => {
    const toClip = mat4.invert(mat4.create(), clipToObject(orbit(standardView('anterior'), 0.4, 0.3), geometry, 4 / 3))!;
    const whole = screenBounds(toClip, [0, 0, 0], [40, 20, 10]);
    const part = screenBounds(toClip, [10, 5, 2], [20, 10, 6]);
    for (let i = 0; i < 200; i++) {
      const p = [Math.random() * 40, Math.random() * 20, Math.random() * 10, 1] as const;
      const c = vec4.transformMat4(vec4.create(), p, toClip);
      const [x, y] = [c[0] / c[3], c[1] / c[3]];
      expect(x).toBeGreaterThanOrEqual(whole[0] - 1e-9);
      expect(x).toBeLessThanOrEqual(whole[2] + 1e-9);
      expect(y).toBeGreaterThanOrEqual(whole[1] - 1e-9);
      expect(y).toBeLessThanOrEqual(whole[3] + 1e-9);
    }
    expect(part[2] - part[0]).toBeLessThan(whole[2] - whole[0]);
    expect(part[3] - part[1]).toBeLessThan(whole[3] - whole[1]);
    expect(whole.every((v) => v >= -1 && v <= 1)).toBe(true);
  });

  it('cover the whole screen when the eye is inside the box', () => {
    const zoomed = { ...standardView('anterior'), zoom: 50 };
    const toClip = mat4.invert(mat4.create(), clipToObject(zoomed, geometry, 1))!;
    expect(screenBounds(toClip, [0, 0, 0], [40, 20, 10])).toEqual([-1, -1, 1, 1]);
  });
});

describe('depth range', () => {
  const geometry = {
    dims: [40, 20, 10] as [number, number, number],
    spacing: [1, 1, 1] as [number, number, number],
    axes: [
      [1, 0, 0],
      [0, 1, 0],
      [0, 0, 1],
    ] as [[number, number, number], [number, number, number], [number, number, number]],
  };
  const toClip = (camera: ReturnType<typeof standardView>) => mat4.invert(mat4.create(), clipToObject(camera, geometry, 4 / 3))!;
  it('holds the volume in every standard view and projection, not when the eye is inside it', () => {
    for (const view of ['anterior', 'posterior', 'left', 'right', 'superior', 'inferior'] as const)
      for (const projection of ['perspective', 'orthographic'] as const)
        expect(boxInDepthRange(toClip(orbit(standardView(view, projection), 0.3, 0.2)), [0, 0, 0], [40, 20, 10])).toBe(true);
    const inside = toClip(zoomBy(standardView('anterior'), 20));
    expect(boxInDepthRange(inside, [0, 0, 0], [40, 20, 10])).toBe(false);
    // A box far beyond the volume lies past the far plane.
    expect(boxInDepthRange(toClip(standardView('anterior')), [0, 0, 0], [40, 2000, 10])).toBe(false);
    expect(boxInDepthRange(toClip(standardView('anterior')), [0, -2000, 0], [40, 20, 10])).toBe(false);
  });
});

describe('fit to the occupied box', () => {
  const width = 1024;
  const height = 768;
  /** The box's picture on screen: its larger side in pixels and its centre in NDC. */
  const picture = (cam: ReturnType<typeof standardView>, lo: [number, number, number], hi: [number, number, number]) => {
    const inverse = clipToObject(cam, geometry, width / height);
    const toClip = mat4.invert(mat4.create(), inverse)!;
    const xs: number[] = [];
    const ys: number[] = [];
    for (let i = 0; i < 8; i++) {
      const p = vec4.transformMat4(vec4.create(), [i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2], 1], toClip);
      xs.push(p[0] / p[3]);
      ys.push(p[1] / p[3]);
    }
    const w = ((Math.max(...xs) - Math.min(...xs)) / 2) * width;
    const h = ((Math.max(...ys) - Math.min(...ys)) / 2) * height;
    return { size: Math.max(w, h), centre: [(Math.max(...xs) + Math.min(...xs)) / 2, (Math.max(...ys) + Math.min(...ys)) / 2] };
  };

  it('fills 80 % of the shorter side with a small off-centre box, in perspective and orthographic, from any side', () => {
    // A box a quarter of the volume's size, in one corner (a skull-stripped brain in its air).
    const lo: [number, number, number] = [10, 20, 30];
    const hi: [number, number, number] = [35, 50, 70];
    for (const projection of ['perspective', 'orthographic'] as const) {
      for (const view of ['anterior', 'left', 'superior'] as const) {
        const start = orbit(standardView(view, projection), 0.3, 0.2);
        const before = picture(start, lo, hi);
        const fitted = fitToBox(start, geometry, lo, hi, width, height);
        const after = picture(fitted, lo, hi);
        expect(before.size / Math.min(width, height)).toBeLessThan(0.5);
        expect(after.size / Math.min(width, height)).toBeCloseTo(0.8, 2);
        expect(Math.abs(after.centre[0]!)).toBeLessThan(0.01);
        expect(Math.abs(after.centre[1]!)).toBeLessThan(0.01);
        expect(fitted.orientation).toEqual(start.orientation);
      }
    }
  });
});

describe('centring the camera on a point', () => {
  it('pans so the point is drawn at the middle, keeping orientation, zoom and projection', () => {
    for (const view of ['anterior', 'left', 'superior'] as const) {
      for (const projection of ['perspective', 'orthographic'] as const) {
        const start = { ...zoomBy(standardView(view, projection), 1.7), pan: [0.2, -0.1] as [number, number] };
        const point: [number, number, number] = [12, -20, 31];
        const centred = centreOn(start, geometry, point);
        expect(centred.orientation).toEqual(start.orientation);
        expect([centred.zoom, centred.projection]).toEqual([start.zoom, start.projection]);
        const [x, y] = projectWorld(centred, geometry, 1.5, point);
        expect(Math.abs(x)).toBeLessThan(1e-6);
        expect(Math.abs(y)).toBeLessThan(1e-6);
        // The point was not at the middle before.
        expect(Math.hypot(...projectWorld(start, geometry, 1.5, point))).toBeGreaterThan(0.01);
      }
    }
  });
});
