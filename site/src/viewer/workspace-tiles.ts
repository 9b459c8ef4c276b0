/**
 * The workspace's view tiles: one element per view over the shared canvas, taking the pointer and
 * keys, with its title and maximise button; the slice views also carry their overlay (edge
 * letters, position readout, value under the pointer, scale bar, crosshair lines, montage tile).
 */
import type { Vec3 } from '../../../contracts/montage';
import type { SliceViewName } from '../../../contracts/view-types';
import {
  crossLines,
  edgeLetters,
  patientToScreen,
  scaleBar,
  SLICE_PLANES,
  type PlaneRotation,
  type SliceFrame,
  type PatientGeometry,
  type SlicePlane,
} from '../raycaster/slice-geometry';
import { montagePoint, type MontageGrid } from '../raycaster/slice-plan';
import type { ThickSlice } from '../raycaster/thick-slice';
import { VIEW_LABELS, VIEW_NAMES, type ViewBox, type ViewName } from './workspace-layout';
import { svgLayer } from './svg-layer';
import { HELP_3D, montageReadout, planeReadout, sliceHelp, thickReadout } from './workspace-readout';

/** Each plane's colour, in its view's title and its outline in the 3D view (3D Slicer's red, green and yellow). */
export const PLANE_COLOURS: Record<SlicePlane, string> = { axial: '#f07474', coronal: '#7fd67f', sagittal: '#f0d060' };

/** Where another plane crosses a slice view: its line, and the handle that turns the planes about the crosshair. */
export interface CrossLine {
  plane: SlicePlane;
  line: HTMLElement;
  handle: HTMLButtonElement;
}

/** A slice view's overlay elements. */
export interface SliceOverlay {
  element: HTMLElement;
  letters: Record<'left' | 'right' | 'top' | 'bottom', HTMLElement>;
  info: HTMLElement;
  value: HTMLElement;
  bar: HTMLElement;
  barLabel: HTMLElement;
  /** The other two planes' lines (none in the montage). */
  lines: CrossLine[];
  tile: HTMLElement;
}

export interface ViewTiles {
  elements: Map<ViewName, HTMLElement>;
  overlays: Map<SliceViewName, SliceOverlay>;
  /** An SVG layer over a view for marks (made on first use). */
  markLayer(view: ViewName): SVGSVGElement;
}

const div = (className: string, parent: HTMLElement, text = ''): HTMLElement => {
  const e = document.createElement('div');
  e.className = className;
  e.textContent = text;
  parent.append(e);
  return e;
};

export function sliceOverlay(name: SliceViewName, element: HTMLElement): SliceOverlay {
  const letters = {
    left: div('ws-letter left', element),
    right: div('ws-letter right', element),
    top: div('ws-letter top', element),
    bottom: div('ws-letter bottom', element),
  };
  const scale = div('ws-scale', element);
  const bar = div('ws-scale-bar', scale);
  const barLabel = div('ws-scale-label', scale);
  return {
    element,
    letters,
    info: div('ws-info', element),
    value: div('ws-value', element),
    bar,
    barLabel,
    lines: name === 'slices' ? [] : crossLineElements(name, element),
    tile: div('ws-tile', element),
  };
}

/** The other planes' lines in a plane's view, each in its plane's colour, with its rotation handle (a button: drag it, or arrow keys). */
function crossLineElements(name: SlicePlane, element: HTMLElement): CrossLine[] {
  return SLICE_PLANES.filter((p) => p !== name).map((plane, k) => {
    // The first other plane crosses the standard view horizontally, the second vertically.
    const line = div(`ws-cross ${k ? 'v' : 'h'}`, element);
    line.dataset['plane'] = plane;
    line.style.background = PLANE_COLOURS[plane];
    const handle = document.createElement('button');
    handle.type = 'button';
    handle.className = 'ws-handle';
    handle.dataset['plane'] = plane;
    handle.style.borderColor = PLANE_COLOURS[plane];
    handle.setAttribute('aria-label', `Rotate the ${VIEW_LABELS[plane]} plane in the ${VIEW_LABELS[name]} view`);
    handle.title = 'Drag, or use the arrow keys, to turn the other two planes about the crosshair (they stay perpendicular)';
    element.append(handle);
    return { plane, line, handle };
  });
}

/** Makes every view's tile in the area; `onMaximise` toggles that view filling the area. */
export function createViewTiles(area: HTMLElement, onMaximise: (view: ViewName) => void): ViewTiles {
  const elements = new Map<ViewName, HTMLElement>();
  const overlays = new Map<SliceViewName, SliceOverlay>();
  for (const name of VIEW_NAMES) {
    const element = document.createElement('div');
    element.className = 'ws-view';
    element.dataset['view'] = name;
    element.setAttribute('role', 'application');
    element.setAttribute('aria-label', name === '3d' ? `3D rendering of the study. ${HELP_3D}` : sliceHelp(name));
    element.tabIndex = 0;
    if (name === '3d') element.id = 'view';
    const title = div('ws-view-title', element, VIEW_LABELS[name]);
    if (name === 'axial' || name === 'coronal' || name === 'sagittal') title.style.borderLeft = `4px solid ${PLANE_COLOURS[name]}`;
    if (name !== '3d') {
      overlays.set(name, sliceOverlay(name, element));
      element.dataset['testid'] = `${name}-view`;
    }
    const maximise = document.createElement('button');
    maximise.type = 'button';
    maximise.className = 'ws-maximise';
    maximise.textContent = '⤢';
    maximise.setAttribute('aria-label', `Maximise the ${VIEW_LABELS[name]} view, or put it back`);
    maximise.addEventListener('click', () => onMaximise(name));
    maximise.addEventListener('pointerdown', (e) => e.stopPropagation());
    element.append(maximise);
    area.append(element);
    elements.set(name, element);
  }
  const markLayers = new Map<ViewName, SVGSVGElement>();
  const markLayer = (name: ViewName) => {
    let layer = markLayers.get(name);
    if (!layer) {
      layer = svgLayer('ws-marks');
      elements.get(name)!.append(layer);
      markLayers.set(name, layer);
    }
    return layer;
  };
  return { elements, overlays, markLayer };
}

function showScale(o: SliceOverlay, mmPerPixel: number, width: number): void {
  const bar = scaleBar(mmPerPixel, width);
  o.bar.style.width = `${bar.pixels}px`;
  o.barLabel.textContent = `${bar.mm} mm`;
}

/** The montage's overlay: the crosshair's tile outlined (grid in CSS pixels), its slice, a scale bar. */
export function drawMontageOverlay(o: SliceOverlay, v: PatientGeometry, grid: MontageGrid, crosshair: Vec3): void {
  const at = montagePoint(v, grid, crosshair);
  const column = at.slice % grid.columns;
  const row = Math.floor(at.slice / grid.columns);
  Object.assign(o.tile.style, {
    left: `${grid.offset.x + column * grid.tile.width}px`,
    top: `${grid.offset.y + row * grid.tile.height}px`,
    width: `${grid.tile.width}px`,
    height: `${grid.tile.height}px`,
  });
  o.info.textContent = montageReadout(at.slice, grid.count);
  showScale(o, (v.dims[0] * v.spacing[0]) / grid.tile.width, grid.tile.width * 2.5);
  o.tile.hidden = false;
}

/** How far from the crosshair a rotation handle sits on its line: a share of the view's shorter side. */
const HANDLE_REACH = 0.36;

/**
 * A plane's overlay (CSS pixels): the edge letters (the patient axes nearest the rotated plane's),
 * the other planes' lines through the crosshair with their handles, the scale bar for its width,
 * its position readout.
 */
export function drawPlaneOverlay(
  o: SliceOverlay,
  v: PatientGeometry,
  frame: SliceFrame,
  crosshair: Vec3,
  thick?: ThickSlice,
  rotation?: PlaneRotation,
): void {
  const { plane, width, height } = frame;
  o.tile.hidden = true;
  const l = edgeLetters(plane, rotation);
  for (const side of ['left', 'right', 'top', 'bottom'] as const) o.letters[side].textContent = l[side];
  const cross = patientToScreen(frame, crosshair);
  const length = Math.hypot(width, height);
  const reach = HANDLE_REACH * Math.min(width, height);
  for (const { plane: other, dx, dy } of crossLines(plane, rotation)) {
    const { line, handle } = o.lines.find((c) => c.plane === other)!;
    // A line twice the view's diagonal, centred on the crosshair and turned about it (the view clips it).
    Object.assign(line.style, {
      left: `${cross.x - length}px`,
      top: `${cross.y - 0.5}px`,
      width: `${2 * length}px`,
      transform: `rotate(${Math.atan2(dy, dx)}rad)`,
    });
    // The handle on the line, on whichever side of the crosshair keeps it inside the view.
    const inside = (s: number) => {
      const [x, y] = [cross.x + s * dx * reach, cross.y + s * dy * reach];
      return x >= 8 && y >= 8 && x <= width - 8 && y <= height - 8;
    };
    const side = inside(1) || !inside(-1) ? 1 : -1;
    handle.style.left = `${cross.x + side * dx * reach}px`;
    handle.style.top = `${cross.y + side * dy * reach}px`;
  }
  showScale(o, frame.mmPerPixel, width);
  const readout = planeReadout(v, plane, crosshair, rotation);
  const slab = thickReadout(v, plane, thick, rotation);
  o.info.textContent = slab ? `${readout.text} · ${slab}` : readout.text;
  o.info.dataset['mm'] = readout.mm.toFixed(3);
  o.info.dataset['index'] = String(readout.index);
}

/** Puts each tile on its box (hiding those not shown) and sizes the canvas's drawing buffer to the area in device pixels. */
export function placeTiles(
  tiles: ViewTiles,
  boxes: ViewBox[],
  canvas: HTMLCanvasElement,
  area: { width: number; height: number },
  ratio: number,
): void {
  for (const [name, element] of tiles.elements) {
    const b = boxes.find((box) => box.view === name);
    element.hidden = !b;
    if (b) Object.assign(element.style, { left: `${b.x}px`, top: `${b.y}px`, width: `${b.width}px`, height: `${b.height}px` });
  }
  const w = Math.max(1, Math.round(area.width * ratio));
  const h = Math.max(1, Math.round(area.height * ratio));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
}
