import type { Mark } from '../../../contracts/api/marks';
import type { Vec3 } from '../../../contracts/montage';
import { PLANE_AXES, type SlicePlane } from '../raycaster/slice-geometry';
import { ellipseAxes, onSlice, rulerLength, sliceThickness } from './marks-model';
import type { Workspace } from './workspace';

import { SVG_NS as SVG } from './svg-layer';
const PLANES: readonly SlicePlane[] = ['axial', 'coronal', 'sagittal'];

/** What the layer draws: the marks, the one being drawn, and the one to highlight. */
export interface MarkScene {
  marks: readonly Pick<Mark, 'id' | 'kind' | 'points' | 'plane' | 'label' | 'colour'>[];
  draft: Pick<Mark, 'kind' | 'points' | 'plane' | 'colour'> | null;
  highlighted: ReadonlySet<string>;
}

function shape(tag: string, attrs: Record<string, string | number>): SVGElement {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

/**
 * Draws marks over the views: in each slice view the marks on its slice (within half a slice
 * thickness), in the 3D view every mark as a labelled marker. SVG over the canvas, so marks never
 * cost a volume frame.
 */
export function drawMarks(workspace: Workspace, scene: MarkScene, thickness: (plane: SlicePlane) => number): void {
  const at = workspace.state.crosshair;
  const views: Array<SlicePlane | '3d'> = [...PLANES, '3d'];
  for (const view of views) {
    const layer = workspace.markLayer(view);
    const parts: SVGElement[] = [];
    const all = scene.draft ? [...scene.marks, { ...scene.draft, id: 'draft', label: '' }] : scene.marks;
    for (const mark of all) {
      if (view !== '3d' && !onSlice(mark, view, at, thickness(view), workspace.state.rotation)) continue;
      const points = mark.points.map((p) => workspace.project(view, p as Vec3));
      if (points.some((p) => !p)) continue;
      const xy = points as Array<{ x: number; y: number }>;
      const strong = scene.highlighted.has(mark.id);
      const stroke = { stroke: mark.colour, 'stroke-width': strong ? 3 : 1.5, fill: 'none', 'data-mark': mark.id };
      if (view === '3d' || mark.kind === 'point' || mark.kind === 'surface') {
        for (const p of view === '3d' && mark.kind !== 'ruler' ? xy.slice(0, 1) : xy)
          parts.push(shape('circle', { ...stroke, cx: p.x, cy: p.y, r: strong ? 6 : 4 }));
        if (view === '3d' && mark.kind === 'ruler')
          parts.push(shape('line', { ...stroke, x1: xy[0]!.x, y1: xy[0]!.y, x2: xy[1]!.x, y2: xy[1]!.y }));
      } else if (mark.kind === 'ruler') {
        parts.push(shape('line', { ...stroke, x1: xy[0]!.x, y1: xy[0]!.y, x2: xy[1]!.x, y2: xy[1]!.y }));
        for (const p of xy) parts.push(shape('circle', { ...stroke, cx: p.x, cy: p.y, r: 2.5 }));
      } else if (mark.kind === 'ellipse' && mark.plane) {
        // The semi-axes in pixels: the same millimetres through the view's own scale.
        const { a, b } = ellipseAxes(mark.plane, mark.points[0] as Vec3, mark.points[1] as Vec3);
        const c = mark.points[0] as Vec3;
        const { right, up } = PLANE_AXES[mark.plane];
        const ex = workspace.project(view, [c[0] + right[0] * a, c[1] + right[1] * a, c[2] + right[2] * a])!;
        const ey = workspace.project(view, [c[0] + up[0] * b, c[1] + up[1] * b, c[2] + up[2] * b])!;
        parts.push(
          shape('ellipse', {
            ...stroke,
            cx: xy[0]!.x,
            cy: xy[0]!.y,
            rx: Math.hypot(ex.x - xy[0]!.x, ex.y - xy[0]!.y),
            ry: Math.hypot(ey.x - xy[0]!.x, ey.y - xy[0]!.y),
          }),
        );
      } else if (mark.kind === 'polygon') {
        parts.push(shape('polygon', { ...stroke, points: xy.map((p) => `${p.x.toFixed(1)},${p.y.toFixed(1)}`).join(' ') }));
      }
      // A ruler says its length wherever it is drawn; other marks their label.
      const words =
        mark.kind === 'ruler'
          ? [mark.label, `${rulerLength(mark.points[0] as Vec3, mark.points[1] as Vec3).toFixed(1)} mm`].filter(Boolean).join(' ')
          : mark.label;
      if (words) {
        const label = shape('text', { x: xy[0]!.x + 7, y: xy[0]!.y - 7, fill: mark.colour, 'font-size': 12 });
        label.textContent = words;
        parts.push(label);
      }
    }
    layer.replaceChildren(...parts);
  }
}

/** The slice thickness of each plane for a volume (the spacing most along its normal). */
export const thicknessOf = (volume: Parameters<typeof sliceThickness>[0]) => (plane: SlicePlane) => sliceThickness(volume, plane);
