import type { Vec3 } from '../../../contracts/montage';
import { projectWorld } from '../raycaster/camera';
import { fitOccupied } from '../raycaster/fit';
import { createInteractiveView, type InteractiveView, type InteractiveViewEvents } from '../raycaster/dom/interactive-view';
import { objectToVoxel, pickSurface } from '../raycaster/picking';
import type { LoadedVolume } from '../raycaster/renderer';
import {
  clampToVolume,
  edgeLetters,
  FITTED,
  nearestVoxel,
  PLANE_AXES,
  patientToScreen,
  scaleBar,
  screenToPatient,
  sliceFrame,
  sliceIndex,
  stepCrosshair,
  volumeCentre,
  voxelToPatient,
  letterOf,
  planeOutline,
  type SlicePlane,
  type SliceViewState,
} from '../raycaster/slice-geometry';
import { montageGrid, montagePick, montagePoint, scaleGrid, type Rect } from '../raycaster/slice-plan';
import { dragSliceWindow } from './slice-windows';
import {
  DEFAULT_LAYOUT,
  layoutViews,
  toggleMaximised,
  VIEW_LABELS,
  VIEW_NAMES,
  type LayoutState,
  type ViewBox,
  type ViewName,
} from './workspace-layout';

import { SLICE_VIEW_NAMES as SLICE_VIEWS, type SliceViewName } from '../../../contracts/view-types';

/** What the workspace shows, beyond the 3D view's own state. */
export interface WorkspaceState {
  layout: LayoutState;
  /** The crosshair, in patient RAS mm. */
  crosshair: Vec3;
  /** Each 2D view's window: the physical values drawn black and white. */
  windows: Record<SliceViewName, [number, number]>;
  /** Nearest-voxel sampling in the slice views (else trilinear). */
  nearest: boolean;
}

export interface Workspace {
  readonly view: InteractiveView;
  /** After a volume was given to the 3D view: the slices follow it, the crosshair goes to its centre. */
  volumeChanged(initialWindow: [number, number]): void;
  readonly state: WorkspaceState;
  setState(next: Partial<WorkspaceState>): void;
  /** Frames what the transfer function leaves visible (the occupied bricks) at about 80 % of the 3D view's shorter side. */
  fit(): void;
  /** The 3D view's rectangle in the drawing buffer (null when not shown). */
  rectOf(view: ViewName): Rect | null;
  /** Redraws every view. */
  redraw(): void;
  /** Whether the slice planes are outlined in the 3D view. */
  showPlanes(on: boolean): void;
  /** Where a patient point is drawn in a view (CSS pixels from its top-left), or null when that view is not shown. */
  project(view: ViewName, p: Vec3): { x: number; y: number } | null;
  /** An SVG layer over a view for marks (made on first use; drawn by the caller, after `onDrawn`). */
  markLayer(view: ViewName): SVGSVGElement;
}

/**
 * A drawing tool that takes the left button in the slice views (and clicks in the 3D view) while
 * it is active, instead of moving the crosshair: `press` on button down, `drag` while it moves,
 * `release` on button up, each with the patient point under the pointer.
 */
export interface WorkspaceTool {
  active(): boolean;
  press(plane: SlicePlane, p: Vec3): void;
  drag(plane: SlicePlane, p: Vec3): void;
  release(plane: SlicePlane, p: Vec3): void;
  /** A click on the 3D view hit the rendered surface there. */
  surface(p: Vec3): void;
}

export interface WorkspaceOptions {
  area: HTMLElement;
  canvas: HTMLCanvasElement;
  /** Units and value mapping for the readout. */
  unit: () => string;
  /** 3D view events (frames, window/level on right-drag). */
  events: InteractiveViewEvents;
  /** After anything of the workspace's own state changed (crosshair, layout, windows). */
  onChange: () => void;
  /** After the views were drawn (slices, or the 3D view's frame): overlays that follow them redraw. */
  onDrawn?: () => void;
  /** The active drawing tool, if any (marks). */
  tool?: WorkspaceTool;
}

interface SliceOverlay {
  element: HTMLElement;
  letters: Record<'left' | 'right' | 'top' | 'bottom', HTMLElement>;
  info: HTMLElement;
  value: HTMLElement;
  bar: HTMLElement;
  barLabel: HTMLElement;
  lineH: HTMLElement;
  lineV: HTMLElement;
  tile: HTMLElement;
}

/** Each plane's colour, in its view's title and its outline in the 3D view (3D Slicer's red, green and yellow). */
export const PLANE_COLOURS: Record<SlicePlane, string> = { axial: '#f07474', coronal: '#7fd67f', sagittal: '#f0d060' };
const SVG = 'http://www.w3.org/2000/svg';

const div = (className: string, parent: HTMLElement, text = ''): HTMLElement => {
  const e = document.createElement('div');
  e.className = className;
  e.textContent = text;
  parent.append(e);
  return e;
};

const HELP_3D =
  '3D view: drag to rotate, shift-drag to pan, wheel or plus and minus to zoom, arrow keys to rotate, click to move the crosshair to the surface, double-click to maximise and fit';
const helpFor = (name: SliceViewName) =>
  name === 'slices'
    ? 'All slices: every stored slice tiled; click a tile to move the crosshair to that slice; right-drag for window; double-click to maximise'
    : `${VIEW_LABELS[name]} slice: click or drag to move the crosshair, wheel, arrow keys or Page Up and Page Down to change slice, control-wheel to zoom, right-drag for window, double-click to maximise`;

/**
 * The reading workspace: one WebGL canvas behind every view (so the slices sample the 3D view's
 * own texture), the views laid out over it as elements that take the pointer and keys, and a
 * crosshair in patient space that links the slice views.
 */
export function createWorkspace(options: WorkspaceOptions): Workspace {
  const { area, canvas } = options;
  const elements = new Map<ViewName, HTMLElement>();
  const overlays = new Map<SliceViewName, SliceOverlay>();
  for (const name of VIEW_NAMES) {
    const element = document.createElement('div');
    element.className = 'ws-view';
    element.dataset['view'] = name;
    element.setAttribute('role', 'application');
    element.setAttribute('aria-label', name === '3d' ? `3D rendering of the study. ${HELP_3D}` : helpFor(name));
    element.tabIndex = 0;
    if (name === '3d') element.id = 'view';
    const title = div('ws-view-title', element, VIEW_LABELS[name]);
    if (name === 'axial' || name === 'coronal' || name === 'sagittal') title.style.borderLeft = `4px solid ${PLANE_COLOURS[name]}`;
    if (name !== '3d') {
      const letters = {
        left: div('ws-letter left', element),
        right: div('ws-letter right', element),
        top: div('ws-letter top', element),
        bottom: div('ws-letter bottom', element),
      };
      if (name !== 'slices') {
        const l = edgeLetters(name);
        for (const side of ['left', 'right', 'top', 'bottom'] as const) letters[side].textContent = l[side];
      }
      const scale = div('ws-scale', element);
      const bar = div('ws-scale-bar', scale);
      const barLabel = div('ws-scale-label', scale);
      overlays.set(name, {
        element,
        letters,
        info: div('ws-info', element),
        value: div('ws-value', element),
        bar,
        barLabel,
        lineH: div('ws-cross h', element),
        lineV: div('ws-cross v', element),
        tile: div('ws-tile', element),
      });
      element.dataset['testid'] = `${name}-view`;
    }
    const maximise = document.createElement('button');
    maximise.type = 'button';
    maximise.className = 'ws-maximise';
    maximise.textContent = '⤢';
    maximise.setAttribute('aria-label', `Maximise the ${VIEW_LABELS[name]} view, or put it back`);
    maximise.addEventListener('click', () => setLayout(toggleMaximised(state.layout, name)));
    maximise.addEventListener('pointerdown', (e) => e.stopPropagation());
    element.append(maximise);
    area.append(element);
    elements.set(name, element);
  }

  const state: WorkspaceState = {
    layout: { ...DEFAULT_LAYOUT },
    crosshair: [0, 0, 0],
    windows: { axial: [0, 1], coronal: [0, 1], sagittal: [0, 1], slices: [0, 1] },
    nearest: false,
  };
  const sliceViews: Record<SliceViewName, SliceViewState> = {
    axial: { ...FITTED },
    coronal: { ...FITTED },
    sagittal: { ...FITTED },
    slices: { ...FITTED },
  };
  let boxes: ViewBox[] = [];
  const ratio = () => window.devicePixelRatio || 1;
  const boxOf = (name: ViewName) => boxes.find((b) => b.view === name) ?? null;
  const rectOf = (name: ViewName): Rect | null => {
    const b = boxOf(name);
    if (!b) return null;
    const r = ratio();
    const x = Math.round(b.x * r);
    const top = Math.round(b.y * r);
    const width = Math.max(1, Math.round((b.x + b.width) * r) - x);
    const height = Math.max(1, Math.round((b.y + b.height) * r) - top);
    return { x, y: canvas.height - top - height, width, height };
  };

  // The slice planes over the 3D view, as outlines (drawn by the page, so moving the crosshair never redraws the volume).
  const planes = document.createElementNS(SVG, 'svg');
  planes.setAttribute('class', 'ws-planes');
  planes.setAttribute('aria-hidden', 'true');
  const outlines = Object.fromEntries(
    (['axial', 'coronal', 'sagittal'] as const).map((plane) => {
      const polygon = document.createElementNS(SVG, 'polygon');
      polygon.setAttribute('stroke', PLANE_COLOURS[plane]);
      polygon.dataset['plane'] = plane;
      planes.append(polygon);
      return [plane, polygon];
    }),
  ) as Record<SlicePlane, SVGPolygonElement>;
  elements.get('3d')!.prepend(planes);
  let showPlanes = true;
  const markLayers = new Map<ViewName, SVGSVGElement>();
  const drawPlanes = () => {
    const v = volume();
    const b = boxOf('3d');
    planes.style.display = showPlanes && v && b ? '' : 'none';
    if (!v || !b || !showPlanes) return;
    for (const plane of ['axial', 'coronal', 'sagittal'] as const) {
      const points = planeOutline(v, plane, state.crosshair).map((p) => {
        const { x, y } = project3d(v, b, p);
        return `${x.toFixed(1)},${y.toFixed(1)}`;
      });
      outlines[plane].setAttribute('points', points.join(' '));
    }
  };
  /** A patient point on the 3D view, in CSS pixels from its top-left. */
  const project3d = (v: LoadedVolume, b: ViewBox, p: Vec3) => {
    const centre = volumeCentre(v);
    const [x, y] = projectWorld(view.renderer.camera, v, b.width / b.height, [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]]);
    return { x: ((x + 1) / 2) * b.width, y: ((1 - y) / 2) * b.height };
  };

  const view = createInteractiveView(
    canvas,
    {
      ...options.events,
      onFrame: (stats) => {
        drawPlanes();
        options.onDrawn?.();
        options.events.onFrame?.(stats);
      },
      onClick: (x, y) => pick(x, y),
      onRestored: () => scheduleSlices(),
    },
    { input: elements.get('3d')!, rect: () => rectOf('3d'), sizesCanvas: false },
  );
  const volume = (): LoadedVolume | null => view.renderer.volume;
  const changed = () => options.onChange();

  // ---- Slice views ------------------------------------------------------------------------
  const frameOf = (name: SlicePlane, width: number, height: number) =>
    sliceFrame(volume()!, name, state.crosshair, sliceViews[name], width, height);
  const cssSize = (name: ViewName) => {
    const b = boxOf(name)!;
    return { width: b.width, height: b.height };
  };

  const valueText = (v: LoadedVolume, p: Vec3): string => {
    const voxel = nearestVoxel(v, p);
    if (!voxel) return '';
    const code = v.codes[voxel[0] + v.dims[0] * (voxel[1] + v.dims[1] * voxel[2])]!;
    const codeMax = v.sixteenBit ? 65535 : 255;
    const value = v.domain.min + (code / codeMax) * (v.domain.max - v.domain.min);
    const unit = options.unit();
    const shown = Number.isInteger(value) ? String(value) : value.toFixed(Math.abs(value) >= 100 ? 1 : 3);
    return `${shown}${unit ? ` ${unit}` : ''}${v.sixteenBit ? ` (stored ${code})` : ''} at voxel ${voxel.join(', ')}`;
  };

  /** The montage as it is drawn (laid out in device pixels), in CSS pixels for the pointer and the outline. */
  const cssMontage = (v: LoadedVolume) => {
    const rect = rectOf('slices')!;
    return scaleGrid(montageGrid(v, rect.width, rect.height), cssSize('slices').width / rect.width);
  };

  const drawOverlay = (name: SliceViewName) => {
    const o = overlays.get(name)!;
    const v = volume();
    const { width, height } = cssSize(name);
    if (!v) return;
    if (name === 'slices') {
      const grid = cssMontage(v);
      const at = montagePoint(v, grid, state.crosshair);
      const column = at.slice % grid.columns;
      const row = Math.floor(at.slice / grid.columns);
      Object.assign(o.tile.style, {
        left: `${grid.offset.x + column * grid.tile.width}px`,
        top: `${grid.offset.y + row * grid.tile.height}px`,
        width: `${grid.tile.width}px`,
        height: `${grid.tile.height}px`,
      });
      o.info.textContent = `Slice ${at.slice} of 0–${grid.count - 1}`;
      const mmPerPixel = (v.dims[0] * v.spacing[0]) / grid.tile.width;
      const bar = scaleBar(mmPerPixel, grid.tile.width * 2.5);
      o.bar.style.width = `${bar.pixels}px`;
      o.barLabel.textContent = `${bar.mm} mm`;
      o.lineH.hidden = o.lineV.hidden = true;
      o.tile.hidden = false;
      return;
    }
    o.tile.hidden = true;
    o.lineH.hidden = o.lineV.hidden = false;
    const frame = frameOf(name, width, height);
    const cross = patientToScreen(frame, state.crosshair);
    o.lineH.style.top = `${cross.y}px`;
    o.lineV.style.left = `${cross.x}px`;
    const bar = scaleBar(frame.mmPerPixel, width);
    o.bar.style.width = `${bar.pixels}px`;
    o.barLabel.textContent = `${bar.mm} mm`;
    const n = PLANE_AXES[name].normal;
    const along = state.crosshair[0] * n[0] + state.crosshair[1] * n[1] + state.crosshair[2] * n[2];
    const letter = letterOf(along >= 0 ? n : [-n[0], -n[1], -n[2]]);
    const { index, count } = sliceIndex(v, name, state.crosshair);
    o.info.textContent = `${letter} ${Math.abs(along).toFixed(1)} mm · slice ${index} of 0–${count - 1}`;
    o.info.dataset['mm'] = along.toFixed(3);
    o.info.dataset['index'] = String(index);
  };

  let slicesPending = 0;
  const drawSlices = () => {
    slicesPending = 0;
    const v = volume();
    if (!v || view.renderer.gl.isContextLost()) return;
    for (const name of SLICE_VIEWS) {
      const rect = rectOf(name);
      if (!rect) continue;
      const window = state.windows[name];
      if (name === 'slices')
        view.renderer.renderSlice({ montage: montageGrid(v, rect.width, rect.height), window, nearest: state.nearest }, rect);
      else view.renderer.renderSlice({ frame: frameOf(name, rect.width, rect.height), window, nearest: state.nearest }, rect);
      drawOverlay(name);
    }
    drawPlanes();
    options.onDrawn?.();
  };
  const scheduleSlices = () => {
    if (!slicesPending) slicesPending = requestAnimationFrame(drawSlices);
  };

  const setCrosshair = (p: Vec3) => {
    const v = volume();
    if (!v) return;
    state.crosshair = clampToVolume(v, p);
    scheduleSlices();
    changed();
  };

  const pick = (x: number, y: number) => {
    const v = volume();
    const b = boxOf('3d');
    if (!v || !b) return;
    const r = view.renderer;
    const hit = pickSurface(
      { ...v, codeMax: v.sixteenBit ? 65535 : 255 },
      r.camera,
      r.params,
      r.tables().post,
      b.width / b.height,
      (x / b.width) * 2 - 1,
      1 - (y / b.height) * 2,
    );
    if (!hit) return;
    const p = voxelToPatient(v, objectToVoxel(v, hit));
    if (options.tool?.active()) options.tool.surface(p);
    else setCrosshair(p);
  };

  for (const name of SLICE_VIEWS) {
    const o = overlays.get(name)!;
    const e = o.element;
    const local = (ev: { clientX: number; clientY: number }) => {
      const box = e.getBoundingClientRect();
      return { x: ev.clientX - box.left, y: ev.clientY - box.top };
    };
    const pointAt = (x: number, y: number): Vec3 | null => {
      const v = volume();
      if (!v) return null;
      const { width, height } = cssSize(name);
      if (name === 'slices') return montagePick(v, cssMontage(v), x, y)?.patient ?? null;
      return screenToPatient(frameOf(name, width, height), x, y);
    };
    let drag: { button: number; x: number; y: number; window: [number, number]; tool: boolean } | null = null;
    e.addEventListener('pointerdown', (ev) => {
      e.focus();
      try {
        e.setPointerCapture(ev.pointerId);
      } catch {
        // A synthetic event: the drag still works while over the view.
      }
      drag = {
        button: ev.button,
        ...local(ev),
        window: state.windows[name],
        tool: ev.button === 0 && name !== 'slices' && !!options.tool?.active(),
      };
      if (ev.button === 0) {
        const p = pointAt(drag.x, drag.y);
        if (p && drag.tool) options.tool!.press(name as SlicePlane, p);
        else if (p) setCrosshair(p);
      }
    });
    e.addEventListener('pointermove', (ev) => {
      const { x, y } = local(ev);
      const v = volume();
      const p = pointAt(x, y);
      o.value.textContent = v && p ? valueText(v, p) : '';
      if (!drag) return;
      if (drag.button === 0 && p && drag.tool) options.tool!.drag(name as SlicePlane, p);
      else if (drag.button === 0 && p && name !== 'slices') setCrosshair(p);
      if (drag.button === 2 && v) {
        state.windows[name] = dragSliceWindow(drag.window, x - drag.x, y - drag.y, v.domain.max - v.domain.min);
        scheduleSlices();
        changed();
      }
    });
    const end = () => (drag = null);
    e.addEventListener('pointerup', (ev) => {
      if (drag?.tool) {
        const { x, y } = local(ev);
        const p = pointAt(x, y);
        if (p) options.tool!.release(name as SlicePlane, p);
      }
      end();
    });
    e.addEventListener('pointercancel', end);
    e.addEventListener('pointerleave', () => (o.value.textContent = ''));
    e.addEventListener('contextmenu', (ev) => ev.preventDefault());
    // While a drawing tool is chosen, clicks belong to it: a quick second click does not maximise.
    e.addEventListener('dblclick', () => {
      if (!options.tool?.active()) setLayout(toggleMaximised(state.layout, name));
    });
    if (name === 'slices') continue;
    const plane = name;
    const step = (voxels: number) => {
      const v = volume();
      if (v) setCrosshair(stepCrosshair(v, plane, state.crosshair, voxels));
    };
    const zoom = (factor: number) => {
      sliceViews[plane] = { ...sliceViews[plane], zoom: Math.min(40, Math.max(0.25, sliceViews[plane].zoom * factor)) };
      scheduleSlices();
    };
    e.addEventListener(
      'wheel',
      (ev) => {
        ev.preventDefault();
        if (ev.ctrlKey) zoom(Math.exp(-ev.deltaY / 300));
        else step((ev.deltaY < 0 ? 1 : -1) * (ev.shiftKey ? 10 : 1));
      },
      { passive: false },
    );
    e.addEventListener('keydown', (ev) => {
      const steps: Record<string, number> = { ArrowUp: 1, ArrowRight: 1, ArrowDown: -1, ArrowLeft: -1, PageUp: 10, PageDown: -10 };
      if (ev.key in steps) step(steps[ev.key]!);
      else if (ev.key === '+' || ev.key === '=') zoom(1.25);
      else if (ev.key === '-') zoom(0.8);
      else if (ev.key === 'Home') {
        sliceViews[plane] = { ...FITTED };
        scheduleSlices();
      } else return;
      ev.preventDefault();
    });
  }
  elements.get('3d')!.addEventListener('dblclick', () => {
    setLayout(toggleMaximised(state.layout, '3d'));
    fit();
  });

  // ---- Layout -----------------------------------------------------------------------------
  const place = () => {
    const width = area.clientWidth;
    const height = area.clientHeight;
    boxes = layoutViews(state.layout, width, height);
    area.dataset['layout'] = state.layout.maximised ? 'maximised' : state.layout.layout;
    for (const [name, element] of elements) {
      const b = boxOf(name);
      element.hidden = !b;
      if (b) Object.assign(element.style, { left: `${b.x}px`, top: `${b.y}px`, width: `${b.width}px`, height: `${b.height}px` });
    }
    const r = ratio();
    const w = Math.max(1, Math.round(width * r));
    const h = Math.max(1, Math.round(height * r));
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
    // Whatever moved is drawn again; the drawing buffer keeps the rest.
    const gl = view.renderer.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.disable(gl.SCISSOR_TEST);
    gl.clearColor(0, 0, 0, 0);
    gl.clear(gl.COLOR_BUFFER_BIT);
    view.schedule();
    scheduleSlices();
  };
  const setLayout = (layout: LayoutState) => {
    state.layout = layout;
    place();
    changed();
  };
  const observer = typeof ResizeObserver === 'undefined' ? null : new ResizeObserver(place);
  observer?.observe(area);
  place();

  const fit = () => {
    const b = boxOf('3d');
    const camera = b ? fitOccupied(view.renderer, b.width, b.height) : null;
    if (camera) view.setCamera(camera);
  };

  return {
    view,
    get state() {
      return state;
    },
    volumeChanged(initial) {
      const v = volume();
      if (!v) return;
      state.crosshair = volumeCentre(v);
      for (const name of SLICE_VIEWS) state.windows[name] = [...initial];
      place();
    },
    setState(next) {
      if (next.layout) state.layout = { ...next.layout };
      if (next.windows) state.windows = { ...state.windows, ...next.windows };
      if (next.nearest !== undefined) state.nearest = next.nearest;
      if (next.crosshair) {
        const v = volume();
        state.crosshair = v ? clampToVolume(v, next.crosshair) : next.crosshair;
      }
      // Only a new layout moves views (and redraws the 3D one); windows, sampling and the crosshair are the 2D views' alone.
      if (next.layout) place();
      else scheduleSlices();
      changed();
    },
    fit,
    rectOf,
    redraw() {
      view.redraw();
      drawSlices();
    },
    showPlanes(on) {
      showPlanes = on;
      drawPlanes();
    },
    project(name, p) {
      const v = volume();
      const b = boxOf(name);
      if (!v || !b || name === 'slices') return null;
      if (name === '3d') return project3d(v, b, p);
      return patientToScreen(frameOf(name, b.width, b.height), p);
    },
    markLayer(name) {
      let layer = markLayers.get(name);
      if (!layer) {
        layer = document.createElementNS(SVG, 'svg');
        layer.setAttribute('class', 'ws-marks');
        layer.setAttribute('aria-hidden', 'true');
        elements.get(name)!.append(layer);
        markLayers.set(name, layer);
      }
      return layer;
    },
  };
}
