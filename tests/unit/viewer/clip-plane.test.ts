import { describe, expect, it } from 'vitest';
import { controlsFromPlane, planeFromControls } from '../../../site/src/viewer/clip-plane';

const keeps = (plane: ReturnType<typeof planeFromControls>, p: [number, number, number]) =>
  plane.normal[0] * p[0] + plane.normal[1] * p[1] + plane.normal[2] * p[2] <= plane.distance + 1e-12;
const corners: Array<[number, number, number]> = [0, 1].flatMap((x) =>
  [0, 1].flatMap((y) => [0, 1].map((z) => [x, y, z] as [number, number, number])),
);

describe('clip plane controls', () => {
  it('depth 1 keeps the whole box, -1 clips it all, 0 halves it through the centre', () => {
    for (const [azimuth, elevation] of [
      [0, 0],
      [30, 20],
      [-135, -60],
      [90, 89],
    ] as const) {
      expect(corners.every((p) => keeps(planeFromControls({ azimuth, elevation, depth: 1 }), p))).toBe(true);
      const none = planeFromControls({ azimuth, elevation, depth: -1 });
      // Only the box's touching face or corner remains (a set of no volume).
      expect(corners.every((p) => none.normal[0] * p[0] + none.normal[1] * p[1] + none.normal[2] * p[2] >= none.distance - 1e-12)).toBe(
        true,
      );
      expect(keeps(none, [0.5, 0.5, 0.5])).toBe(false);
      expect(keeps(planeFromControls({ azimuth, elevation, depth: 0 }), [0.5, 0.5, 0.5])).toBe(true);
    }
  });

  it('azimuth 0, elevation 0 cuts along x: depth 0 keeps the left half', () => {
    const plane = planeFromControls({ azimuth: 0, elevation: 0, depth: 0 });
    expect(plane.normal[0]).toBeCloseTo(1, 12);
    expect(plane.distance).toBeCloseTo(0.5, 12);
    expect(keeps(plane, [0.4, 0.9, 0.1])).toBe(true);
    expect(keeps(plane, [0.6, 0.1, 0.9])).toBe(false);
  });

  it('round-trips through the sliders, also for an unnormalised normal', () => {
    const c = { azimuth: 37.5, elevation: -22, depth: 0.3 };
    const back = controlsFromPlane(planeFromControls(c));
    expect(back.azimuth).toBeCloseTo(c.azimuth, 9);
    expect(back.elevation).toBeCloseTo(c.elevation, 9);
    expect(back.depth).toBeCloseTo(c.depth, 9);
    const scaled = planeFromControls(c);
    const twice = controlsFromPlane({ normal: scaled.normal.map((x) => x * 2) as [number, number, number], distance: scaled.distance * 2 });
    expect(twice.depth).toBeCloseTo(c.depth, 9);
  });
});
