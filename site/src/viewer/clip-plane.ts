import type { Vec3 } from '../../../contracts/montage';

/**
 * The clip plane as the viewer's three sliders see it: a direction (azimuth and elevation in
 * degrees, in the volume's texture axes) and a depth from -1 (everything clipped) to 1 (nothing).
 * The renderer keeps points p (0..1 per axis) with dot(normal, p) <= distance.
 */
export interface PlaneControls {
  azimuth: number;
  elevation: number;
  depth: number;
}

const RAD = Math.PI / 180;

/** Half the box's width along a unit normal: the depth scale. */
const halfWidth = (n: Vec3) => 0.5 * (Math.abs(n[0]) + Math.abs(n[1]) + Math.abs(n[2]));
const dotCentre = (n: Vec3) => 0.5 * (n[0] + n[1] + n[2]);

export function planeFromControls(c: PlaneControls): { normal: Vec3; distance: number } {
  const el = c.elevation * RAD;
  const az = c.azimuth * RAD;
  const normal: Vec3 = [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
  return { normal, distance: dotCentre(normal) + c.depth * halfWidth(normal) };
}

export function controlsFromPlane(plane: { normal: Vec3; distance: number }): PlaneControls {
  const length = Math.hypot(...plane.normal);
  const n = plane.normal.map((x) => x / length) as Vec3;
  const d = plane.distance / length;
  return {
    azimuth: Math.atan2(n[1], n[0]) / RAD,
    elevation: Math.asin(Math.max(-1, Math.min(1, n[2]))) / RAD,
    depth: (d - dotCentre(n)) / halfWidth(n),
  };
}
