import type { Vec3 } from '../../../contracts/montage';
import type { Defines, UniformValue } from './shader-inputs';
import { clipToTexture, patientToScreen, patientToVoxel, voxelToPatient, type PatientGeometry, type SliceFrame } from './slice-geometry';
import { THICK_DEFINE, thickSamples, thickStepTexture, type ThickSlice } from './thick-slice';
import type { ValueDomain } from './transfer-function';

/** A rectangle of the drawing buffer in device pixels, from its lower-left corner (GL's way). */
export interface Rect {
  x: number;
  y: number;
  width: number;
  height: number;
}

/** The all-slices montage laid out in a view: tiles of one voxel slice each, in stored order. */
export interface MontageGrid {
  columns: number;
  rows: number;
  count: number;
  /** Each tile's size in pixels (the slice's aspect in millimetres). */
  tile: { width: number; height: number };
  /** The grid's offset inside the view (it is centred), pixels from the top-left. */
  offset: { x: number; y: number };
  /** Mirror a tile's x or y so the patient's right is on the left and anterior up, as in the axial view. */
  flip: [boolean, boolean];
}

/** One slice view's draw: a plane through the crosshair, or the montage. */
export interface SliceDraw {
  frame?: SliceFrame;
  montage?: MontageGrid;
  /** Physical values drawn black and white. */
  window: [number, number];
  nearest: boolean;
  /** Output the codes themselves (R high byte, G low byte) instead of grey: for tests. */
  raw?: boolean;
  /** A thick slice (a plane only): MIP, MinIP or mean through this many mm. */
  thick?: ThickSlice;
  /** A segmentation drawn over the grey (its codes and colours held by the renderer's label layer). */
  labels?: SliceLabels;
}

/** How a segmentation is drawn over a slice view. */
export interface SliceLabels {
  /** 0..1: how much a shown segment's colour covers the grey. */
  opacity: number;
  /** Only each segment's edge in the view, else filled. */
  outline: boolean;
  /** The codes take 16 bits (RG8 texels). */
  sixteen: boolean;
}

/** The tile grid that shows every slice of the volume as large as the view allows. */
export function montageGrid(g: PatientGeometry, width: number, height: number): MontageGrid {
  const count = g.dims[2];
  const wMm = g.dims[0] * g.spacing[0];
  const hMm = g.dims[1] * g.spacing[1];
  let best = { columns: 1, rows: count, scale: 0 };
  for (let columns = 1; columns <= count; columns++) {
    const rows = Math.ceil(count / columns);
    const scale = Math.min(width / (columns * wMm), height / (rows * hMm));
    if (scale > best.scale) best = { columns, rows, scale };
  }
  const tile = { width: Math.max(1, Math.floor(wMm * best.scale)), height: Math.max(1, Math.floor(hMm * best.scale)) };
  const offset = { x: Math.floor((width - best.columns * tile.width) / 2), y: Math.floor((height - best.rows * tile.height) / 2) };
  // Voxel x pointing to the patient's right would put it on the screen's right: mirror it.
  return { columns: best.columns, rows: best.rows, count, tile, offset, flip: [g.axes[0][0] > 0, g.axes[1][1] < 0] };
}

/** A grid measured in other pixels (device → CSS): offsets and tiles scaled, fractions kept. */
export function scaleGrid(grid: MontageGrid, factor: number): MontageGrid {
  return {
    ...grid,
    tile: { width: grid.tile.width * factor, height: grid.tile.height * factor },
    offset: { x: grid.offset.x * factor, y: grid.offset.y * factor },
  };
}

/** The montage tile under a pixel of the view (x right, y down) and the patient point it shows, or null. */
export function montagePick(g: PatientGeometry, grid: MontageGrid, x: number, y: number): { slice: number; patient: Vec3 } | null {
  const column = Math.floor((x - grid.offset.x) / grid.tile.width);
  const row = Math.floor((y - grid.offset.y) / grid.tile.height);
  if (column < 0 || row < 0 || column >= grid.columns || row >= grid.rows) return null;
  const slice = row * grid.columns + column;
  if (slice >= grid.count) return null;
  let u = (x - grid.offset.x) / grid.tile.width - column;
  let v = 1 - ((y - grid.offset.y) / grid.tile.height - row);
  if (grid.flip[0]) u = 1 - u;
  if (grid.flip[1]) v = 1 - v;
  return { slice, patient: voxelToPatient(g, [u * g.dims[0] - 0.5, v * g.dims[1] - 0.5, slice]) };
}

/** Where a patient point lies in the montage: its tile's slice and the pixel (x right, y down). */
export function montagePoint(g: PatientGeometry, grid: MontageGrid, p: Vec3): { slice: number; x: number; y: number } {
  const [i, j, k] = patientToVoxel(g, p);
  const slice = Math.min(grid.count - 1, Math.max(0, Math.round(k)));
  let u = (i + 0.5) / g.dims[0];
  let v = (j + 0.5) / g.dims[1];
  if (grid.flip[0]) u = 1 - u;
  if (grid.flip[1]) v = 1 - v;
  const column = slice % grid.columns;
  const row = Math.floor(slice / grid.columns);
  return { slice, x: grid.offset.x + (column + u) * grid.tile.width, y: grid.offset.y + (row + 1 - v) * grid.tile.height };
}

/** A physical value as a normalised sample value of this volume (code / code max). */
export function normalised(domain: ValueDomain, value: number): number {
  return (value - domain.min) / (domain.max - domain.min);
}

/**
 * The screen rectangle (the view's clip space, x0 y0 x1 y1) that the volume's box can cover in a
 * slice view: only those pixels are shaded, the rest stay cleared black. A pixel's margin keeps the
 * edge voxels whole.
 */
export function sliceBounds(g: PatientGeometry, f: SliceFrame): [number, number, number, number] {
  const xs: number[] = [];
  const ys: number[] = [];
  for (let c = 0; c < 8; c++) {
    const p = patientToScreen(
      f,
      voxelToPatient(
        g,
        [0, 1, 2].map((a) => ((c >> a) & 1 ? g.dims[a]! - 0.5 : -0.5)),
      ),
    );
    xs.push(p.x);
    ys.push(p.y);
  }
  // On whole pixels: a corner between pixels would be snapped by the rasteriser, and the texture
  // coordinates interpolated from it would shift with it (by codes, in a steep 16-bit volume).
  const px = (v: number, n: number) => Math.min(n, Math.max(0, v));
  const x = (v: number) => (px(v, f.width) / f.width) * 2 - 1;
  const y = (v: number) => 1 - (px(v, f.height) / f.height) * 2;
  return [
    x(Math.floor(Math.min(...xs)) - 1),
    y(Math.ceil(Math.max(...ys)) + 1),
    x(Math.ceil(Math.max(...xs)) + 1),
    y(Math.floor(Math.min(...ys)) - 1),
  ];
}

/**
 * One draw into the view `view` (device pixels of the drawing buffer): the program variant, its
 * uniforms and the rectangle to draw in. Pure: the WebGL layer only carries it out.
 */
export function planSlice(
  volume: PatientGeometry & { sixteenBit: boolean; domain: ValueDomain },
  draw: SliceDraw,
  view: Rect,
): { rect: Rect; defines: Defines; uniforms: Record<string, UniformValue> } {
  const grid = draw.montage;
  const identity = new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
  // The montage draws only its grid (centred; the rest of the view stays black).
  const rect = grid
    ? {
        x: view.x + grid.offset.x,
        y: view.y + view.height - grid.offset.y - grid.rows * grid.tile.height,
        width: grid.columns * grid.tile.width,
        height: grid.rows * grid.tile.height,
      }
    : view;
  const uniforms: Record<string, UniformValue> = {
    uClipToTexture: { kind: 'mat4', value: draw.frame ? (clipToTexture(volume, draw.frame) as Float32Array) : identity },
    uRect: { kind: '4f', value: draw.frame ? sliceBounds(volume, draw.frame) : [-1, -1, 1, 1] },
    uWindow: { kind: '2f', value: [normalised(volume.domain, draw.window[0]), normalised(volume.domain, draw.window[1])] },
    uMontage: { kind: '3i', value: grid ? [grid.columns, grid.rows, grid.count] : [0, 0, 0] },
    uFlip: { kind: '2f', value: grid ? [grid.flip[0] ? 1 : 0, grid.flip[1] ? 1 : 0] : [0, 0] },
  };
  const samples = draw.frame && draw.thick ? thickSamples(volume, draw.frame, draw.thick.mm) : { stepMm: 1, half: 0 };
  const thick = draw.frame && draw.thick && samples.half > 0 ? THICK_DEFINE[draw.thick.mode] : 0;
  uniforms['uThickStep'] = { kind: '3f', value: thick ? thickStepTexture(volume, draw.frame!, samples.stepMm) : [0, 0, 0] };
  uniforms['uThickHalf'] = { kind: '1i', value: thick ? samples.half : 0 };
  uniforms['uLabelOpacity'] = { kind: '1f', value: draw.labels ? Math.min(1, Math.max(0, draw.labels.opacity)) : 0 };
  const defines: Defines = {
    MONTAGE: Boolean(grid),
    SIXTEEN_BIT: volume.sixteenBit,
    NEAREST: draw.nearest,
    RAW: Boolean(draw.raw),
    THICK: thick,
    LABELS: Boolean(draw.labels),
    LABEL16: Boolean(draw.labels?.sixteen),
    LABEL_OUTLINE: Boolean(draw.labels?.outline),
  };
  return { rect, defines, uniforms };
}
