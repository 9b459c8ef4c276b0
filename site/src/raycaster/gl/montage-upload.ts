/**
 * A montage on its way to the GPU: its slab textures are made first (the current volume stays shown
 * until `finish`), then each decoded page goes up as it arrives and may be closed at once. A volume
 * planned at reduced resolution is gathered in full on the CPU instead and box-filtered at the end.
 */
import { coarseGeometry, type MontageManifest } from '../../../../contracts/montage';
import { decodePageIn2d } from '../dom/decode-pages';
import { downsampleCodes, type GpuLimits, type VolumePlan } from '../limits';
import type { LoadedVolume } from '../volume-data';
import { ContextLostError } from './program';
import { allocateVolume, readVolumeCodes, uploadMontagePage, uploadVolumeData } from './textures';

/** One montage on its way to the GPU (Renderer.beginMontage). */
export interface MontageUpload {
  readonly plan: VolumePlan;
  /** Uploads page `index` (decoded with no colour conversion and no premultiplication). */
  page(index: number, bitmap: ImageBitmap): void;
  /** Makes the montage the current volume (every page must have been given). */
  finish(): void;
  /** Frees what was made, leaving the current volume as it was. */
  cancel(): void;
}

/** Hands the finished volume, its plan and textures, and what to tell the user (or null) to the renderer. */
export type AdoptVolume = (volume: LoadedVolume, plan: VolumePlan, textures: WebGLTexture[], notice: string | null) => void;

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
  const { plan, textures } = allocateVolume(gl, manifest.dims, sixteenBit, limits);
  const voxels = manifest.dims[0] * manifest.dims[1] * manifest.dims[2];
  // A volume held at reduced resolution is box-filtered from all its codes, gathered here.
  const full = plan.factor > 1 ? (sixteenBit ? new Uint16Array(voxels) : new Uint8Array(voxels)) : null;
  const given = new Set<number>();
  let open = true;
  const free = () => {
    if (open) for (const t of textures) gl.deleteTexture(t);
    open = false;
  };
  return {
    plan,
    page(index, bitmap) {
      if (!open) throw new Error('this montage upload is over');
      if (full) decodePageIn2d(manifest, index, bitmap, full);
      else uploadMontagePage(gl, textures, plan.slabs, manifest, index, bitmap);
      given.add(index);
    },
    finish() {
      if (!open) throw new Error('this montage upload is over');
      if (given.size !== manifest.pages.length)
        throw new Error(`${manifest.pages.length - given.size} page(s) of the montage were not given`);
      if (gl.isContextLost()) throw new ContextLostError();
      open = false;
      if (!full) {
        const codes = readVolumeCodes(gl, textures, plan.slabs, manifest.dims, sixteenBit);
        adopt({ dims: manifest.dims, spacing: manifest.spacing, axes, origin, sixteenBit, domain, codes }, plan, textures, null);
        return;
      }
      const small = downsampleCodes(full, manifest.dims, plan.factor);
      uploadVolumeData(gl, textures, plan.slabs, { dims: small.dims, codes: small.codes, codeMax });
      const geometry = coarseGeometry(manifest.dims, manifest.spacing, origin, axes, small.dims);
      adopt(
        { dims: small.dims, spacing: geometry.spacing, axes, origin: geometry.origin, sixteenBit, domain, codes: small.codes },
        plan,
        textures,
        `Shown at reduced resolution (${small.dims.join('×')} of ${manifest.dims.join('×')} voxels): ${plan.reason}.`,
      );
    },
    cancel: free,
  };
}
