/**
 * The three slice planes (rotated as the slice views are) outlined over the 3D view, in their views' colours: an SVG layer the page
 * draws, so moving the crosshair never redraws the volume.
 */
import type { Vec3 } from '../../../contracts/montage';
import { projectWorld, type CameraState } from '../raycaster/camera';
import {
  planeOutline,
  SLICE_PLANES,
  volumeCentre,
  type PatientGeometry,
  type PlaneRotation,
  type SlicePlane,
} from '../raycaster/slice-geometry';
import type { ViewBox } from './workspace-layout';
import { SVG_NS, svgLayer } from './svg-layer';
import { PLANE_COLOURS } from './workspace-tiles';

/** A patient point on the 3D view, in CSS pixels from its top-left. */
export function project3d(camera: CameraState, v: PatientGeometry, b: ViewBox, p: Vec3): { x: number; y: number } {
  const centre = volumeCentre(v);
  const [x, y] = projectWorld(camera, v, b.width / b.height, [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]]);
  return { x: ((x + 1) / 2) * b.width, y: ((1 - y) / 2) * b.height };
}

export interface PlaneOutlines {
  /** Draws the outlines through the crosshair, or hides them when off or when there is no volume or view. */
  draw(v: PatientGeometry | null, box: ViewBox | null, camera: CameraState, crosshair: Vec3, rotation?: PlaneRotation): void;
  /** Whether they are shown at all. */
  show(on: boolean): void;
}

/** The outlines' layer, first child of the 3D view's element. */
export function createPlaneOutlines(host: HTMLElement): PlaneOutlines {
  const planes = svgLayer('ws-planes');
  const outlines = Object.fromEntries(
    SLICE_PLANES.map((plane) => {
      const polygon = document.createElementNS(SVG_NS, 'polygon');
      polygon.setAttribute('stroke', PLANE_COLOURS[plane]);
      polygon.dataset['plane'] = plane;
      planes.append(polygon);
      return [plane, polygon];
    }),
  ) as Record<SlicePlane, SVGPolygonElement>;
  host.prepend(planes);
  let shown = true;
  return {
    draw(v, box, camera, crosshair, rotation) {
      planes.style.display = shown && v && box ? '' : 'none';
      if (!v || !box || !shown) return;
      for (const plane of SLICE_PLANES) {
        const points = planeOutline(v, plane, crosshair, rotation).map((p) => {
          const { x, y } = project3d(camera, v, box, p);
          return `${x.toFixed(1)},${y.toFixed(1)}`;
        });
        outlines[plane].setAttribute('points', points.join(' '));
      }
    },
    show(on) {
      shown = on;
    },
  };
}
