/**
 * A montage on its way to the GPU: its slab textures are asked for first (the current volume stays
 * shown until `finish`; the device's answer is read at the first page, so the pages' fetching and
 * decoding overlap the GPU's clearing of the memory), then each decoded page's slices go up as
 * they arrive (a page at once, or band by band as the page workers decode them) and its brick
 * ranges are folded in, so nothing is left to do over the whole volume
 * at the end. The codes are then held once, in the textures (read back on demand, textureCodes).
 * A volume planned at reduced resolution is gathered in full on the CPU instead and box-filtered
 * at the end.
 */
import { coarseGeometry, type MontageManifest } from '../../../../contracts/montage';
import { downsampleCodes, type GpuLimits, type VolumePlan } from '../limits';
import { emptyRanges, foldLayers, type BrickRanges } from '../occupancy';
import { pageToCodes, type DecodedPage, type SliceBand } from '../page-decode';
import { arrayReader, type LoadedVolume } from '../volume-data';
import { ContextLostError } from './program';
import { requestVolume, textureCodes, uploadCodes, uploadVolumeData } from './textures';

/**
 * Where the time of an upload went, in milliseconds (decoding in the page workers, summed over
 * them; uploading: the calls that hand the slices to the GPU, not the waits between them).
 */
export interface UploadTimings {
  decodeMs: number;
  uploadMs: number;
  rangesMs: number;
}

/** One montage on its way to the GPU (Renderer.beginMontage). */
export interface MontageUpload {
  readonly plan: VolumePlan;
  /**
   * Resolves once the device has answered for the textures (page would not wait for it then): a
   * streaming caller awaits it before its first page, so its event loop stays free meanwhile.
   */
  ready(): Promise<void>;
  /** Uploads page `index` (decoded by page-decode.ts). */
  page(index: number, page: DecodedPage): void;
  /**
   * As `page`, a few slices at a time, each going up once the GPU has applied the one before the
   * last (awaited, not blocking this thread), so the GPU's staging memory holds a few slices, not a
   * page; it resolves once its slices are handed to the GPU, so their buffer is free again. A page
   * whose slices went up already (`streamSlices`: it holds no codes) has its brick ranges taken.
   */
  streamPage(index: number, page: DecodedPage): Promise<void>;
  /** Some consecutive slices of a page, as `streamPage` uploads them (the page follows, without codes). */
  streamSlices(slices: SliceBand): Promise<void>;
  /** Makes the montage the current volume (every page must have been given). */
  finish(): void;
  /** Frees what was made, leaving the current volume as it was. */
  cancel(): void;
  readonly timings: UploadTimings;
}

/** Hands the finished volume, its plan and textures, what to tell the user (or null), and its brick ranges where they are known, to the renderer. */
export type AdoptVolume = (
  volume: LoadedVolume,
  plan: VolumePlan,
  textures: WebGLTexture[],
  notice: string | null,
  ranges?: BrickRanges,
) => void;

/** How often a streaming upload looks whether the device has answered for its textures, or applied a piece. */
const ANSWER_POLL_MS = 4;

/** Slices a streamed page goes up in at a time: 8 MB of a 512² 16-bit CT. */
const PIECE_SLICES = 16;

/** Resolves once `done` holds, looked at every few ms (a fence's status changes only between tasks). */
function until(done: () => boolean): Promise<void> {
  return new Promise((resolve) => {
    const look = () => (done() ? resolve() : setTimeout(look, ANSWER_POLL_MS));
    look();
  });
}

/** Resolves once the GPU has got through what was asked of it so far (a fence). */
async function applied(gl: WebGL2RenderingContext): Promise<void> {
  const fence = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
  gl.flush();
  if (!fence) return;
  await until(() => gl.isContextLost() || gl.getSyncParameter(fence, gl.SYNC_STATUS) === gl.SIGNALED);
  gl.deleteSync(fence);
}

/**
 * Uploads slices PIECE_SLICES at a time through `put`, a piece only once the GPU has applied the
 * one before the last (a fence), so its staging memory holds two pieces at most. The caller goes
 * on as soon as its piece is handed to the GPU, which copies it then: a band's buffer can go back
 * to its worker at once. Measured (bench:render, 4 runs each), one piece at a time instead of two
 * kept the 512×512×2048 CT's page workers waiting: its first frame 6.2–7.4 s against 5.5–6.2 s,
 * for a peak 0.04 times the textures lower on the 512×512×1024 CT (1.39–1.42 against 1.43–1.48).
 */
function sliceStream(
  gl: WebGL2RenderingContext,
  plane: number,
  open: () => boolean,
  timings: UploadTimings,
  put: (piece: SliceBand) => void,
): (slices: SliceBand) => Promise<void> {
  let applying: Array<Promise<void>> = [Promise.resolve(), Promise.resolve()];
  const upPiece = async (piece: SliceBand) => {
    const before = applying[0]!;
    let applies!: () => void;
    applying = [applying[1]!, new Promise((resolve) => (applies = resolve))];
    try {
      await before;
      if (!open()) throw new Error('this montage upload is over');
      const started = performance.now();
      put(piece);
      timings.uploadMs += performance.now() - started;
    } catch (err) {
      applies();
      throw err;
    }
    void applied(gl).then(applies);
  };
  return async (slices) => {
    for (let k = 0; k < slices.codes.length / plane; k += PIECE_SLICES) {
      const count = Math.min(PIECE_SLICES, slices.sliceCount - k);
      await upPiece({ firstSlice: slices.firstSlice + k, sliceCount: count, codes: slices.codes.subarray(k * plane, (k + count) * plane) });
    }
  };
}

/** Starts a montage's upload under these limits; `adopt` receives the volume once every page is in. */
export function beginMontageUpload(
  gl: WebGL2RenderingContext,
  manifest: MontageManifest,
  limits: GpuLimits,
  adopt: AdoptVolume,
): MontageUpload {
  const sixteenBit = manifest.encoding.kind === 'gray16';
  const codeMax = sixteenBit ? 65535 : 255;
  const { slope, intercept } = manifest.value;
  const domain = { min: intercept, max: codeMax * slope + intercept };
  const { axes, origin } = manifest.orientation;
  const { dims } = manifest;
  // The device's answer to the textures is read at the first page, not waited for here.
  const request = requestVolume(gl, dims, sixteenBit, limits);
  let { plan, textures } = request;
  let confirmed = false;
  const voxels = dims[0] * dims[1] * dims[2];
  const held = () => {
    // A volume held at reduced resolution is box-filtered from all its codes, gathered here.
    const full = plan.factor > 1 ? (sixteenBit ? new Uint16Array(voxels) : new Uint8Array(voxels)) : null;
    return { reader: textureCodes(gl, textures, plan.slabs, sixteenBit), full, ranges: full ? null : emptyRanges(dims) };
  };
  let { reader, full, ranges } = held();
  const confirm = () => {
    if (confirmed) return;
    confirmed = true;
    const answer = request.confirm();
    if (answer.textures === textures) return;
    ({ plan, textures } = answer);
    ({ reader, full, ranges } = held());
  };
  const timings: UploadTimings = { decodeMs: 0, uploadMs: 0, rangesMs: 0 };
  const given = new Set<number>();
  let open = true;
  const free = () => {
    if (open) for (const t of textures) gl.deleteTexture(t);
    if (!confirmed) request.drop();
    open = false;
  };
  let answer: Promise<void> | null = null;
  const fold = (page: DecodedPage) => {
    const started = performance.now();
    foldLayers(ranges!, page.ranges);
    timings.rangesMs += performance.now() - started;
  };
  const whole = (index: number, page: DecodedPage) => {
    if (!open) throw new Error('this montage upload is over');
    confirm();
    timings.decodeMs += page.decodeMs;
    if (full) pageToCodes(page, full, dims[0] * dims[1]);
    else {
      const started = performance.now();
      uploadCodes(gl, textures, plan.slabs, dims, sixteenBit, page);
      // One voxel of the page read back: the GPU applies the staged upload now and its staging
      // memory is freed, instead of every page's waiting beside the textures until the first frame.
      reader.box([0, 0, page.firstSlice], [0, 0, page.firstSlice]);
      timings.uploadMs += performance.now() - started;
      fold(page);
    }
    given.add(index);
  };
  const upSlices = sliceStream(
    gl,
    dims[0] * dims[1],
    () => open,
    timings,
    (piece) => uploadCodes(gl, textures, plan.slabs, dims, sixteenBit, piece),
  );
  return {
    get plan() {
      return plan;
    },
    timings,
    ready() {
      answer ??= until(() => confirmed || !open || request.answered()).then(() => {
        if (open) confirm();
      });
      return answer;
    },
    page: whole,
    async streamPage(index, page) {
      if (!open) throw new Error('this montage upload is over');
      confirm();
      // A volume gathered on the CPU (reduced resolution) takes the page's codes at once.
      if (full) return whole(index, page);
      timings.decodeMs += page.decodeMs;
      await upSlices(page);
      fold(page);
      given.add(index);
    },
    async streamSlices(slices) {
      if (!open) throw new Error('this montage upload is over');
      confirm();
      if (full) pageToCodes(slices, full, dims[0] * dims[1]);
      else await upSlices(slices);
    },
    finish() {
      if (!open) throw new Error('this montage upload is over');
      if (given.size !== manifest.pages.length)
        throw new Error(`${manifest.pages.length - given.size} page(s) of the montage were not given`);
      if (gl.isContextLost()) throw new ContextLostError();
      confirm();
      open = false;
      if (!full) {
        adopt({ dims, spacing: manifest.spacing, axes, origin, sixteenBit, domain, reader }, plan, textures, null, ranges!);
        return;
      }
      const small = downsampleCodes(full, dims, plan.factor);
      uploadVolumeData(gl, textures, plan.slabs, { dims: small.dims, codes: small.codes, codeMax });
      const geometry = coarseGeometry(dims, manifest.spacing, origin, axes, small.dims);
      adopt(
        {
          dims: small.dims,
          spacing: geometry.spacing,
          axes,
          origin: geometry.origin,
          sixteenBit,
          domain,
          codes: small.codes,
          reader: arrayReader(small.codes, small.dims),
        },
        plan,
        textures,
        `Shown at reduced resolution (${small.dims.join('×')} of ${dims.join('×')} voxels): ${plan.reason}.`,
      );
    },
    cancel: free,
  };
}
