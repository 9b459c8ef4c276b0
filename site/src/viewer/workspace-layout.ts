/** The workspace's views and how they share the viewport area. Pure. */
import type { LayoutName, ViewName } from '../../../contracts/view-types';
import type { Rect } from '../raycaster/slice-plan';

export { LAYOUT_NAMES, VIEW_NAMES, type LayoutName, type ViewName } from '../../../contracts/view-types';

export const VIEW_LABELS: Record<ViewName, string> = {
  '3d': '3D',
  axial: 'Axial',
  coronal: 'Coronal',
  sagittal: 'Sagittal',
  slices: 'All slices',
};

export interface LayoutState {
  layout: LayoutName;
  /** The view shown alone (single) or large (1+3). */
  main: ViewName;
  /** A view double-clicked to fill the area, or null. */
  maximised: ViewName | null;
}

export const DEFAULT_LAYOUT: LayoutState = { layout: '2x2', main: '3d', maximised: null };

/** A view's box in CSS pixels from the area's top-left corner. */
export interface ViewBox {
  view: ViewName;
  x: number;
  y: number;
  width: number;
  height: number;
}

const FOUR: readonly ViewName[] = ['3d', 'axial', 'coronal', 'sagittal'];

/** The boxes of the views shown, with `gap` pixels between them. */
export function layoutViews(state: LayoutState, width: number, height: number, gap = 2): ViewBox[] {
  const box = (view: ViewName, x: number, y: number, w: number, h: number): ViewBox => ({
    view,
    x: Math.round(x),
    y: Math.round(y),
    width: Math.max(1, Math.round(w)),
    height: Math.max(1, Math.round(h)),
  });
  if (state.maximised) return [box(state.maximised, 0, 0, width, height)];
  if (state.layout === 'single') return [box(state.main, 0, 0, width, height)];
  if (state.layout === '2x2') {
    // The four-up: 3D and axial above, coronal and sagittal below; the montage takes the 3D's place when it is the main view.
    const views = FOUR.map((v) => (v === '3d' && state.main === 'slices' ? 'slices' : v));
    const w = (width - gap) / 2;
    const h = (height - gap) / 2;
    return views.map((v, i) => box(v, (i % 2) * (w + gap), Math.floor(i / 2) * (h + gap), w, h));
  }
  // 1+3: the main view large on the left (or on top when the area is tall), three small ones beside it.
  const others = FOUR.filter((v) => v !== state.main).slice(0, 3);
  if (width >= height) {
    const small = Math.min((width - gap) / 3, ((height - 2 * gap) / 3) * 1.4);
    const big = width - small - gap;
    const h = (height - 2 * gap) / 3;
    return [box(state.main, 0, 0, big, height), ...others.map((v, i) => box(v, big + gap, i * (h + gap), small, h))];
  }
  const small = (height - gap) / 3;
  const w = (width - 2 * gap) / 3;
  return [box(state.main, 0, 0, width, height - small - gap), ...others.map((v, i) => box(v, i * (w + gap), height - small, w, small))];
}

/** Double-click: maximise a view, or put it back. */
export function toggleMaximised(state: LayoutState, view: ViewName): LayoutState {
  return { ...state, maximised: state.maximised === view ? null : view };
}

/**
 * A view's box in the drawing buffer's device pixels, origin at the bottom left as WebGL's viewport
 * has it; edges are rounded on their own so that neighbouring views share them exactly.
 */
export function deviceRect(b: ViewBox, ratio: number, bufferHeight: number): Rect {
  const x = Math.round(b.x * ratio);
  const top = Math.round(b.y * ratio);
  const width = Math.max(1, Math.round((b.x + b.width) * ratio) - x);
  const height = Math.max(1, Math.round((b.y + b.height) * ratio) - top);
  return { x, y: bufferHeight - top - height, width, height };
}
