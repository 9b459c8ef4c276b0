import { mat4 } from 'gl-matrix';
import type { Vec3 } from '../../../contracts/montage';
import { boxInDepthRange, clipToObject, extentMm, radiusMm, screenBounds, type CameraState, type VolumeGeometry } from './camera';
import type { Defines, UniformValue } from './shader-inputs';
import { settleShininess, stepMm, type RenderParams, type ShininessRun } from './render-params';
import { TABLE_SIZE } from './transfer-function';

/** A texture-space box (0..1 per axis), or null for "nothing there". */
export type Box = { min: Vec3; max: Vec3 } | null;

/** Everything a frame is decided from: plain data, no WebGL. */
export interface FrameInputs {
  volume: VolumeGeometry & { sixteenBit: boolean };
  params: RenderParams;
  camera: CameraState;
  /** The view's size in device pixels, and its lower-left corner in the drawing buffer (0, 0 when absent). */
  canvas: { width: number; height: number; x?: number; y?: number };
  /** Fraction of the resolution (below 1 while the user drags: twice the step too). */
  scale: number;
  /** The brick grid, when there is one (empty-space skipping needs it). */
  bricks: { size: number; counts: Vec3 } | null;
  /** The box around the bricks the transfer function leaves visible. */
  occupied: Box;
  /** Triangles the entry pass would rasterise (0: it has none). */
  entryTriangles: number;
  /** Normalised values outside which the TF has no opacity. */
  visible: [number, number];
  /** How long the shininess has held (settleShininess). */
  shininessRun: ShininessRun;
  /** A segmentation drawn in the 3D view (on the volume's grid), or null. */
  labels?: { opacity: number; context: number } | null;
}

export type { UniformValue } from './shader-inputs';

/** What a frame does, decided in full before any GL call. */
export interface FramePlan {
  /** The size drawn at; `reduced` draws into an offscreen target of that size, then scales it up. */
  viewport: { width: number; height: number };
  reduced: boolean;
  /** Object space → clip space (null when the camera matrix could not be inverted). */
  toClip: mat4 | null;
  /** The volume's box in object space (mm). */
  extentMm: Vec3;
  /** Rasterise the occupied bricks' faces first, so rays start at the nearest one. */
  entryPass: boolean;
  /** Nothing can show (the clip and occupied boxes do not meet): clear only. */
  empty: boolean;
  /** The program variant, and a faster one to use instead once it has compiled (null: none). */
  defines: Defines;
  preferredDefines: Defines | null;
  shininessRun: ShininessRun;
  /** Every uniform of the raycasting program but the texture units. */
  uniforms: Record<string, UniformValue>;
}

const f1 = (value: number): UniformValue => ({ kind: '1f', value });
const i1 = (value: number): UniformValue => ({ kind: '1i', value });
const f3 = (value: readonly number[]): UniformValue => ({ kind: '3f', value: [value[0]!, value[1]!, value[2]!] });

/** The shader's compile-time switches for these parameters. `shininess`: a whole exponent to compile in, or 0 for pow. */
export function switches(p: RenderParams, sixteenBit: boolean, skipping: boolean, entry: boolean, shininess = 0, labels = false): Defines {
  const mode = ['composite', 'mip', 'minip', 'average'].indexOf(p.mode);
  if (mode !== 0) return { MODE: mode, SIXTEEN_BIT: sixteenBit };
  const lighting: Defines = p.lighting.enabled ? { LIGHTING: true, SHININESS: shininess } : { LIGHTING: false };
  return {
    MODE: 0,
    SIXTEEN_BIT: sixteenBit,
    PREINTEGRATED: p.classification === 'preintegrated',
    ...lighting,
    SKIPPING: skipping,
    ENTRY: entry,
    ...(labels ? { LABELS: true } : {}),
  };
}

/** Decides a frame: passes, program variant, target size and uniforms. Pure. */
export function planFrame(input: FrameInputs): FramePlan {
  const { volume, params: p, camera, canvas, occupied } = input;
  const scale = Math.min(1, input.scale);
  const reduced = scale < 1;
  const viewport = reduced
    ? { width: Math.max(1, Math.round(canvas.width * scale)), height: Math.max(1, Math.round(canvas.height * scale)) }
    : { width: canvas.width, height: canvas.height };
  // Segments in the 3D view (composite only): classified by their codes wherever they are; the
  // bricks holding a shown segment count as occupied (tf-tables.ts), so skipping never jumps one.
  const labels = p.mode === 'composite' ? (input.labels ?? null) : null;
  const skipping = input.bricks !== null && p.emptySpaceSkipping;
  const extent = extentMm(volume);
  const step = stepMm(p, volume.spacing) * (reduced ? 2 : 1);
  const toObject = clipToObject(camera, volume, canvas.width / canvas.height);
  const toClip = mat4.invert(mat4.create(), toObject);
  // Only the pixels whose rays can meet the clip box (and, in composite with skipping, the
  // occupied box) run the shader; the rest stay cleared, which is what those rays would give.
  const useOccupied = skipping && p.mode === 'composite';
  const lo = [0, 1, 2].map((i) => Math.max(p.clip.min[i]!, useOccupied ? (occupied?.min[i] ?? 1) : 0) * extent[i]!) as Vec3;
  const hi = [0, 1, 2].map((i) => Math.min(p.clip.max[i]!, useOccupied ? (occupied?.max[i] ?? 0) : 1) * extent[i]!) as Vec3;
  const empty = lo.some((v, i) => v >= hi[i]!);
  // Rays start at the nearest occupied brick, found by rasterising the occupied bricks' faces,
  // when every face lies between the near and far planes (none is cut off: the whole occupied
  // box, since a brick the clip box cuts is drawn whole).
  const mm = (box: NonNullable<Box>, corner: 'min' | 'max') => box[corner].map((v, i) => v * extent[i]!) as Vec3;
  const entryPass = Boolean(
    useOccupied &&
      !empty &&
      toClip &&
      occupied &&
      input.entryTriangles > 0 &&
      boxInDepthRange(toClip, mm(occupied, 'min'), mm(occupied, 'max')),
  );
  const settled = settleShininess(input.shininessRun, p.lighting.shininess, !reduced);
  const brick = input.bricks ?? { size: 1, counts: [1, 1, 1] as Vec3 };
  const plane = p.clip.plane;
  const rect = toClip
    ? screenBounds(toClip, lo, hi, 4 / Math.min(viewport.width, viewport.height))
    : ([-1, -1, 1, 1] as [number, number, number, number]);
  return {
    viewport,
    reduced,
    toClip,
    extentMm: extent,
    entryPass,
    empty,
    defines: switches(p, volume.sixteenBit, skipping, entryPass, 0, Boolean(labels)),
    preferredDefines: settled.whole ? switches(p, volume.sixteenBit, skipping, entryPass, settled.whole, Boolean(labels)) : null,
    shininessRun: settled.run,
    uniforms: {
      uClipToObject: { kind: 'mat4', value: toObject as Float32Array },
      uExtentOS: f3(extent),
      uClipMin: f3(p.clip.min),
      uClipMax: f3(p.clip.max),
      uPlaneOn: i1(plane ? 1 : 0),
      uPlaneTS: { kind: '4f', value: plane ? [plane.normal[0], plane.normal[1], plane.normal[2], plane.distance] : [0, 0, 0, 0] },
      uStepMm: f1(step),
      uMaxSteps: i1(Math.ceil((2 * radiusMm(volume)) / step) + 2),
      uJitter: i1(p.jitter ? 1 : 0),
      uLight: { kind: '4f', value: [p.lighting.ambient, p.lighting.diffuse, p.lighting.specular, p.lighting.shininess] },
      uEarlyTermination: f1(p.earlyTermination),
      uWindow: { kind: '2f', value: p.window },
      uBrickMm: f3(volume.spacing.map((s) => s * brick.size)),
      uBrickScale: f3(volume.dims.map((n, i) => n / (brick.size * brick.counts[i]!))),
      uTableSize: f1(TABLE_SIZE),
      uVisible: { kind: '2f', value: input.visible },
      // A segment's opacity per voxel, corrected for the step (the paper's opacity correction).
      uLabelAlpha: f1(labels ? 1 - (1 - Math.min(0.999, Math.max(0, labels.opacity))) ** (step / Math.min(...volume.spacing)) : 0),
      uLabelContext: f1(labels ? Math.min(1, Math.max(0, labels.context)) : 1),
      uOccupiedMin: f3(skipping ? (occupied?.min ?? [1, 1, 1]) : [0, 0, 0]),
      uOccupiedMax: f3(skipping ? (occupied?.max ?? [0, 0, 0]) : [1, 1, 1]),
      uEntryMarginMm: f1(0.25 * Math.min(...volume.spacing)),
      uRect: { kind: '4f', value: rect },
      uViewport: { kind: '2f', value: [viewport.width, viewport.height] },
      // A reduced frame is drawn offscreen from (0, 0), then scaled into the view.
      uOrigin: { kind: '2f', value: reduced ? [0, 0] : [canvas.x ?? 0, canvas.y ?? 0] },
    },
  };
}
