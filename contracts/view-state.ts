import {
  LAYOUT_NAMES,
  SLICE_VIEW_NAMES,
  VIEW_NAMES,
  type CameraState,
  type Clip,
  type LayoutName,
  type Lighting,
  type Mode,
  type PriorView,
  type ThickView,
  type TransferFunction,
  type ViewName,
  type WorkspaceView,
} from './view-types';

/**
 * Everything a reviewer's view depends on, as data: the URL fragment of a shared link and the
 * `view` a feedback entry stores. Pure (no DOM), a contract: the viewer writes it and the Worker validates entries with the same code.
 *
 * The text form is compact and readable: `v=1&c=…&t=…&m=…&l=…&k=…&s=…&w=…`, numbers in their
 * shortest exact spelling (so a state restores bit for bit), lists comma-separated, transfer-function
 * points separated by `;`. Only characters that need no escaping in a fragment are used.
 * Version 2 adds the reading workspace: `g=` layout, main and maximised view, `x=` the crosshair
 * (RAS mm), `y=` the four 2D views' windows, `n=` nearest sampling. Version 1 texts still decode
 * exactly as before (with no workspace).
 * Version 3 adds the segmentation layer (shared with the second-reading parts to come): `z=` the
 * segmentation's id, opacity, fill or outline and the 3D view's choice, `h=` the segment values
 * hidden (`a:b` a run of values), `q=` colours
 * changed from the segmentation's own (`value:rrggbb`), and `u=` each plane's thick slab (mm and
 * MIP, MinIP or average, axial then coronal then sagittal), and `r=` the slice planes' rotation
 * (oblique reading: a unit quaternion x, y, z, w), and `p=` a prior shown beside (its dataset id,
 * plane letter: a, c, s, or x for all three, offset in mm and window). A state with none of these is written as version 2, as
 * before.
 */
export interface ViewState {
  camera: CameraState;
  tf: TransferFunction;
  mode: Mode;
  lighting: Lighting;
  clip: Clip;
  /** Distance between samples in voxels (1 / samples per voxel). */
  stepVoxels: number;
  /** For MIP, MinIP and average: the normalised values shown as black and white. */
  window: [number, number];
  /** The reading workspace (version 2); absent in version 1 texts. */
  workspace?: WorkspaceView;
  /** The segmentation layer (version 3, with a workspace); absent where the study shows none. */
  segmentation?: SegmentationView;
}

/** What the 3D view draws of the segments: with the study faint around them, the segments only, or none. */
export const SEGMENTS_3D = ['faint', 'only', 'off'] as const;
export type Segments3d = (typeof SEGMENTS_3D)[number];

/** The segmentation layer of a view: which segmentation, how it is drawn, what differs from its own table. */
export interface SegmentationView {
  /** The segmentation's id (a stored one's 24 hex digits; a local study's `local-N`). */
  id: string;
  /** 0..1 */
  opacity: number;
  outline: boolean;
  in3d: Segments3d;
  /** Segment values hidden, ascending. */
  hidden: number[];
  /** Colours changed from the segmentation's own, by segment value, ascending. */
  colours: Array<{ value: number; colour: [number, number, number] }>;
}

export const VIEW_STATE_VERSION = 3;
/** Versions this code reads. */
const READABLE_VERSIONS = ['1', '2', '3'];
/** A segmentation id in a view. */
const SEGMENTATION_VIEW_ID = /^[A-Za-z0-9-]{1,40}$/;
/** The range of segment values (a label map's int32 or uint32 values). */
const MIN_SEGMENT_VALUE = -(2 ** 31);
const MAX_SEGMENT_VALUE = 2 ** 32 - 1;
/** Largest crosshair coordinate accepted (mm). */
const MAX_MM = 1e5;
export const MAX_TF_POINTS = 48;
/** Longest text accepted (the feedback table's column holds 8,000 characters). */
export const MAX_VIEW_STATE_LENGTH = 4000;

/** Mode letters. A Map, not an object: user text never reaches Object.prototype (`m=constructor`). */
const MODES = new Map<string, Mode>([
  ['c', 'composite'],
  ['x', 'mip'],
  ['n', 'minip'],
  ['a', 'average'],
]);
const MODE_LETTER: Record<Mode, string> = { composite: 'c', mip: 'x', minip: 'n', average: 'a' };

export class ViewStateError extends Error {
  override name = 'ViewStateError';
}

const num = (n: number) => {
  if (!Number.isFinite(n)) throw new ViewStateError('a number in the view is not finite');
  return Object.is(n, -0) ? '0' : String(n);
};
const list = (values: readonly number[]) => values.map(num).join(',');

/** The state as fragment text (without the leading '#'). */
export function encodeViewState(state: ViewState): string {
  const { camera, clip, lighting } = state;
  const parts = [
    `v=${VIEW_STATE_VERSION}`,
    `c=${list([...camera.orientation, camera.zoom, ...camera.pan])},${camera.projection === 'orthographic' ? 'o' : 'p'}`,
    `t=${state.tf.map((p) => list([p.value, p.r, p.g, p.b, p.a])).join(';')}`,
    `m=${MODE_LETTER[state.mode]}`,
    `l=${lighting.enabled ? 1 : 0},${list([lighting.ambient, lighting.diffuse, lighting.specular, lighting.shininess])}`,
    `k=${list([...clip.min, ...clip.max, ...(clip.plane ? [...clip.plane.normal, clip.plane.distance] : [])])}`,
    `s=${num(state.stepVoxels)}`,
    `w=${list(state.window)}`,
  ];
  const ws = state.workspace;
  if (ws) {
    parts.push(
      `g=${ws.layout},${ws.main},${ws.maximised ?? '-'}`,
      `x=${list(ws.crosshair)}`,
      `y=${SLICE_VIEW_NAMES.map((v) => list(ws.windows[v])).join(',')}`,
      `n=${ws.nearest ? 1 : 0}`,
    );
    const thick = ws.thick && THICK_PLANES.some((p) => ws.thick![p].mm > 0) ? ws.thick : null;
    if (state.segmentation) parts.push(...segmentationParts(state.segmentation));
    if (thick) parts.push(`u=${THICK_PLANES.map((p) => `${num(thick[p].mm)},${THICK_LETTER[thick[p].mode]}`).join(',')}`);
    const rotation = ws.rotation && !isStandardRotation(ws.rotation) ? ws.rotation : null;
    if (rotation) parts.push(`r=${list(rotation)}`);
    if (ws.prior) parts.push(`p=${ws.prior.datasetId},${PRIOR_LETTER[ws.prior.plane]},${list(ws.prior.offset)},${list(ws.prior.window)}`);
    if (!state.segmentation && !thick && !rotation && !ws.prior) parts[0] = 'v=2';
  } else {
    parts[0] = 'v=1';
  }
  const text = parts.join('&');
  if (text.length > MAX_VIEW_STATE_LENGTH) throw new ViewStateError('the view is too long to share');
  return text;
}

/** Integer values as runs: `1:4,7,9:10` for 1, 2, 3, 4, 7, 9, 10 (ascending, distinct). */
function runs(values: readonly number[]): string {
  const out: string[] = [];
  for (let i = 0; i < values.length; ) {
    let j = i;
    while (j + 1 < values.length && values[j + 1] === values[j]! + 1) j++;
    out.push(j > i ? `${num(values[i]!)}:${num(values[j]!)}` : num(values[i]!));
    i = j + 1;
  }
  return out.join(',');
}

const SEGMENTS_3D_LETTER: Record<Segments3d, string> = { faint: 'f', only: 's', off: 'n' };
const THICK_PLANES = ['axial', 'coronal', 'sagittal'] as const;
const THICK_LETTER: Record<ThickView['mode'], string> = { mip: 'x', minip: 'n', average: 'a' };
/** The thickest slab a view names (mm). */
export const MAX_THICK_MM = 500;

/** Whether a plane rotation leaves the planes standard (no turn: x, y and z zero). */
const isStandardRotation = (q: readonly number[]) => q[0] === 0 && q[1] === 0 && q[2] === 0;

/** `r=`: the planes' rotation, a unit quaternion. */
function parseRotation(text: string): NonNullable<WorkspaceView['rotation']> {
  const q = parseList(text, 'the plane rotation', [4], -1.001, 1.001) as [number, number, number, number];
  if (Math.abs(Math.hypot(...q) - 1) > 1e-3) throw new ViewStateError('the plane rotation is not a rotation');
  return q;
}

const PRIOR_PLANES = new Map<string, PriorView['plane']>([
  ['a', 'axial'],
  ['c', 'coronal'],
  ['s', 'sagittal'],
  ['x', 'all'],
]);
const PRIOR_LETTER: Record<PriorView['plane'], string> = { axial: 'a', coronal: 'c', sagittal: 's', all: 'x' };
/** The largest prior offset a view names (mm). */
const MAX_PRIOR_OFFSET_MM = 1000;

/** `p=`: the prior beside, its plane, offset and window. */
function parsePrior(text: string): PriorView {
  const [datasetId, letter, ...numbers] = text.split(',');
  if (!/^[A-Za-z0-9-]{1,64}$/.test(datasetId ?? '')) throw new ViewStateError('the prior of the view is not an id');
  const plane = PRIOR_PLANES.get(letter ?? '');
  if (!plane) throw new ViewStateError("the prior's plane is not a, c, s or x");
  const [ox, oy, oz, lo, hi] = parseList(numbers.join(','), "the prior's offset and window", [5]) as [
    number,
    number,
    number,
    number,
    number,
  ];
  if ([ox, oy, oz].some((v) => Math.abs(v) > MAX_PRIOR_OFFSET_MM)) throw new ViewStateError("the prior's offset is out of range");
  if (!(hi > lo) || Math.abs(lo) > 1e9 || Math.abs(hi) > 1e9) throw new ViewStateError("the prior's window is empty");
  return { datasetId: datasetId!, plane, offset: [ox, oy, oz], window: [lo, hi] };
}

/** `u=`: each plane's slab, axial then coronal then sagittal. */
function parseThick(text: string): NonNullable<WorkspaceView['thick']> {
  const items = text.split(',');
  if (items.length !== 6) throw new ViewStateError(`the thick slabs have ${items.length} values`);
  return Object.fromEntries(
    THICK_PLANES.map((plane, k) => {
      const mm = parseNumber(items[2 * k]!, 'a slab thickness', 0, MAX_THICK_MM);
      const mode = (Object.keys(THICK_LETTER) as Array<ThickView['mode']>).find((m) => THICK_LETTER[m] === items[2 * k + 1]);
      if (!mode) throw new ViewStateError('a slab mode is not x, n or a');
      return [plane, { mm, mode }];
    }),
  ) as NonNullable<WorkspaceView['thick']>;
}

/** The parts of a segmentation layer (version 3): `z=`, then `h=` or `e=` when anything is hidden, `q=` when a colour changed. */
function segmentationParts(seg: SegmentationView): string[] {
  const hidden = [...new Set(seg.hidden)].sort((a, b) => a - b);
  const parts = [`z=${seg.id},${num(seg.opacity)},${seg.outline ? 'o' : 'f'},${SEGMENTS_3D_LETTER[seg.in3d]}`];
  if (hidden.length) parts.push(`h=${runs(hidden)}`);
  if (seg.colours.length)
    parts.push(`q=${seg.colours.map((c) => `${num(c.value)}:${c.colour.map((v) => v.toString(16).padStart(2, '0')).join('')}`).join(',')}`);
  return parts;
}

/** Strict number parsing: plain decimal spellings only, finite, within [min, max]. */
function parseNumber(text: string, what: string, min = -Infinity, max = Infinity): number {
  if (!/^-?(\d+(\.\d*)?|\.\d+)(e[-+]?\d+)?$/i.test(text)) throw new ViewStateError(`${what} is not a number`);
  const n = Number(text);
  if (!Number.isFinite(n) || n < min || n > max) throw new ViewStateError(`${what} is out of range`);
  return n;
}

function parseList(text: string, what: string, counts: number[], min?: number, max?: number): number[] {
  const items = text.split(',');
  if (!counts.includes(items.length)) throw new ViewStateError(`${what} has ${items.length} values`);
  return items.map((item) => parseNumber(item, what, min, max));
}

function fields(text: string): Map<string, string> {
  const map = new Map<string, string>();
  for (const part of text.split('&')) {
    const eq = part.indexOf('=');
    if (eq <= 0) throw new ViewStateError('the view is not in key=value form');
    const key = part.slice(0, eq);
    if (map.has(key)) throw new ViewStateError(`the view names ${key} twice`);
    map.set(key, part.slice(eq + 1));
  }
  return map;
}

function need(map: Map<string, string>, key: string, what: string): string {
  const value = map.get(key);
  if (value === undefined) throw new ViewStateError(`the view has no ${what}`);
  return value;
}

function parseCamera(text: string): CameraState {
  const items = text.split(',');
  const letter = items.pop();
  if (letter !== 'p' && letter !== 'o') throw new ViewStateError('the camera projection is unknown');
  const [qx, qy, qz, qw, zoom, px, py] = parseList(items.join(','), 'the camera', [7]) as [
    number,
    number,
    number,
    number,
    number,
    number,
    number,
  ];
  const norm = Math.hypot(qx, qy, qz, qw);
  if (Math.abs(norm - 1) > 1e-3) throw new ViewStateError('the camera orientation is not a rotation');
  if (zoom < 0.01 || zoom > 100) throw new ViewStateError('the camera zoom is out of range');
  if (Math.abs(px) > 100 || Math.abs(py) > 100) throw new ViewStateError('the camera pan is out of range');
  return { orientation: [qx, qy, qz, qw], zoom, pan: [px, py], projection: letter === 'o' ? 'orthographic' : 'perspective' };
}

/** Throws unless a transfer function is one a view may hold (point count, ranges, order). */
export function checkTransferFunction(tf: TransferFunction): TransferFunction {
  if (tf.length < 2 || tf.length > MAX_TF_POINTS) throw new ViewStateError(`the transfer function needs 2 to ${MAX_TF_POINTS} points`);
  for (const { value, r, g, b, a } of tf) {
    if (![value, r, g, b, a].every((x) => typeof x === 'number' && Number.isFinite(x)))
      throw new ViewStateError('a transfer-function point is not five numbers');
    if ([r, g, b, a].some((x) => x < 0 || x > 1)) throw new ViewStateError('a transfer-function colour or opacity is outside 0..1');
    if (Math.abs(value) > 1e9) throw new ViewStateError('a transfer-function value is out of range');
  }
  for (let i = 1; i < tf.length; i++)
    if (tf[i]!.value < tf[i - 1]!.value) throw new ViewStateError('the transfer-function points are not in increasing order');
  return tf;
}

/** Throws unless lighting values are in range (0..1 for the terms, 1..1000 for shininess). */
export function checkLighting(l: Lighting): Lighting {
  if (
    typeof l.enabled !== 'boolean' ||
    ![l.ambient, l.diffuse, l.specular, l.shininess].every((x) => typeof x === 'number' && Number.isFinite(x))
  )
    throw new ViewStateError('the lighting is not a switch and four numbers');
  if ([l.ambient, l.diffuse, l.specular].some((x) => x < 0 || x > 1) || l.shininess < 1 || l.shininess > 1000)
    throw new ViewStateError('the lighting is out of range');
  return l;
}

function parseTf(text: string): TransferFunction {
  const points = text.split(';');
  if (points.length > MAX_TF_POINTS) throw new ViewStateError(`the transfer function needs 2 to ${MAX_TF_POINTS} points`);
  return checkTransferFunction(
    points.map((p) => {
      const [value, r, g, b, a] = parseList(p, 'a transfer-function point', [5]) as [number, number, number, number, number];
      return { value, r, g, b, a };
    }),
  );
}

function parseClip(text: string): Clip {
  const items = parseList(text, 'the clip', [6, 10]);
  const min = items.slice(0, 3) as [number, number, number];
  const max = items.slice(3, 6) as [number, number, number];
  if ([...min, ...max].some((x) => x < 0 || x > 1) || min.some((m, i) => m > max[i]!))
    throw new ViewStateError('the clip box is out of range');
  if (items.length === 6) return { min, max, plane: null };
  const normal = items.slice(6, 9) as [number, number, number];
  const distance = items[9]!;
  if (Math.hypot(...normal) < 1e-6 || Math.abs(distance) > 10) throw new ViewStateError('the clip plane is invalid');
  return { min, max, plane: { normal, distance } };
}

function segmentValue(text: string): number {
  const n = parseNumber(text, 'a segment value', MIN_SEGMENT_VALUE, MAX_SEGMENT_VALUE);
  if (!Number.isInteger(n)) throw new ViewStateError('a segment value is not an integer');
  return n;
}

/** Runs of values back to the values (at most `limit` of them). */
function parseRuns(text: string, limit: number): number[] {
  const values: number[] = [];
  for (const item of text.split(',')) {
    const [from, to, ...rest] = item.split(':');
    if (rest.length) throw new ViewStateError('a run of segment values is not a:b');
    const a = segmentValue(from!);
    const b = to === undefined ? a : segmentValue(to);
    if (b < a || values.length + (b - a + 1) > limit || (values.length && a <= values.at(-1)!))
      throw new ViewStateError('the segment values are not in increasing runs');
    for (let v = a; v <= b; v++) values.push(v);
  }
  return values;
}

/** The most hidden segments a view names (a label map's most). */
const MAX_VIEW_SEGMENTS = 65535;

function parseSegmentation(map: Map<string, string>): SegmentationView | undefined {
  const z = map.get('z');
  if (z === undefined) {
    if (map.has('h') || map.has('q')) throw new ViewStateError('the view hides or colours segments of no segmentation');
    return undefined;
  }
  const [id, opacityText, style, letter, ...rest] = z.split(',');
  if (rest.length || !SEGMENTATION_VIEW_ID.test(id ?? '')) throw new ViewStateError('the segmentation of the view is not an id');
  const opacity = parseNumber(opacityText ?? '', 'the segmentation opacity', 0, 1);
  if (style !== 'f' && style !== 'o') throw new ViewStateError('the segmentation drawing is not f or o');
  const in3d = SEGMENTS_3D.find((v) => SEGMENTS_3D_LETTER[v] === letter);
  if (!in3d) throw new ViewStateError("the segments' 3D view is unknown");
  const hidden = map.has('h') ? parseRuns(map.get('h')!, MAX_VIEW_SEGMENTS) : [];
  const colours: SegmentationView['colours'] = [];
  for (const item of map.has('q') ? map.get('q')!.split(',') : []) {
    const m = /^(-?\d+):([0-9a-f]{6})$/.exec(item);
    if (!m) throw new ViewStateError('a segment colour is not value:rrggbb');
    const value = segmentValue(m[1]!);
    if (colours.length && value <= colours.at(-1)!.value) throw new ViewStateError('the segment colours are not in increasing order');
    colours.push({ value, colour: [0, 2, 4].map((i) => Number.parseInt(m[2]!.slice(i, i + 2), 16)) as [number, number, number] });
  }
  return { id: id!, opacity, outline: style === 'o', in3d, hidden, colours };
}

function parseWorkspace(map: Map<string, string>): WorkspaceView {
  const [layout, main, maximised, ...rest] = need(map, 'g', 'layout').split(',');
  if (rest.length || !LAYOUT_NAMES.includes(layout as LayoutName)) throw new ViewStateError('the layout is unknown');
  if (!VIEW_NAMES.includes(main as ViewName) || (maximised !== '-' && !VIEW_NAMES.includes(maximised as ViewName)))
    throw new ViewStateError('a view of the layout is unknown');
  const crosshair = parseList(need(map, 'x', 'crosshair'), 'the crosshair', [3], -MAX_MM, MAX_MM) as [number, number, number];
  const w = parseList(need(map, 'y', 'slice windows'), 'the slice windows', [8], -1e9, 1e9);
  const windows = Object.fromEntries(
    SLICE_VIEW_NAMES.map((v, i) => {
      const pair: [number, number] = [w[2 * i]!, w[2 * i + 1]!];
      if (!(pair[1] > pair[0])) throw new ViewStateError('a slice window is empty');
      return [v, pair];
    }),
  ) as WorkspaceView['windows'];
  const nearest = need(map, 'n', 'sampling');
  if (nearest !== '0' && nearest !== '1') throw new ViewStateError('the sampling switch is not 0 or 1');
  return {
    layout: layout as LayoutName,
    main: main as ViewName,
    maximised: maximised === '-' ? null : (maximised as ViewName),
    crosshair,
    windows,
    nearest: nearest === '1',
  };
}

/** Parses fragment text (with or without '#'); throws ViewStateError with a plain reason. */
export function decodeViewState(input: string): ViewState {
  const text = input.startsWith('#') ? input.slice(1) : input;
  if (text.length === 0 || text.length > MAX_VIEW_STATE_LENGTH) throw new ViewStateError('the view is empty or too long');
  const map = fields(text);
  const version = map.get('v') ?? '';
  if (!READABLE_VERSIONS.includes(version)) throw new ViewStateError('the view was made by another version of Tessera');
  const known = new Set([
    ...['v', 'c', 't', 'm', 'l', 'k', 's', 'w'],
    ...(version !== '1' ? ['g', 'x', 'y', 'n'] : []),
    ...(version === '3' ? ['z', 'h', 'q', 'u', 'r', 'p'] : []),
  ]);
  for (const key of map.keys()) if (!known.has(key)) throw new ViewStateError(`the view has an unknown part ${key.slice(0, 8)}`);
  const mode = MODES.get(need(map, 'm', 'mode'));
  if (!mode) throw new ViewStateError('the view mode is unknown');
  const lightingText = need(map, 'l', 'lighting').split(',');
  const enabled = lightingText.shift();
  if (enabled !== '0' && enabled !== '1') throw new ViewStateError('the lighting switch is not 0 or 1');
  const [ambient, diffuse, specular, shininess] = parseList(lightingText.join(','), 'the lighting', [4]) as [
    number,
    number,
    number,
    number,
  ];
  const lighting = checkLighting({ enabled: enabled === '1', ambient, diffuse, specular, shininess });
  const [w0, w1] = parseList(need(map, 'w', 'window'), 'the window', [2], 0, 1) as [number, number];
  if (!(w1 > w0)) throw new ViewStateError('the window is empty');
  const parsed = version !== '1' ? parseWorkspace(map) : undefined;
  const thick = version === '3' && map.has('u') ? parseThick(map.get('u')!) : undefined;
  const rotation = version === '3' && map.has('r') ? parseRotation(map.get('r')!) : undefined;
  const prior = version === '3' && map.has('p') ? parsePrior(map.get('p')!) : undefined;
  const workspace = parsed && { ...parsed, ...(thick ? { thick } : {}), ...(rotation ? { rotation } : {}), ...(prior ? { prior } : {}) };
  const segmentation = version === '3' ? parseSegmentation(map) : undefined;
  return {
    ...(workspace ? { workspace } : {}),
    ...(segmentation ? { segmentation } : {}),
    camera: parseCamera(need(map, 'c', 'camera')),
    tf: parseTf(need(map, 't', 'transfer function')),
    mode,
    lighting,
    clip: parseClip(need(map, 'k', 'clip')),
    stepVoxels: parseNumber(need(map, 's', 'step'), 'the step', 0.05, 8),
    window: [w0, w1],
  };
}

/** decodeViewState without the throw: null when the text is not a view. */
export function tryDecodeViewState(input: string): ViewState | null {
  try {
    return decodeViewState(input);
  } catch (err) {
    if (err instanceof ViewStateError) return null;
    throw err;
  }
}
