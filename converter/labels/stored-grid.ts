/**
 * Whether a study read again is the study a dataset stores: a segmentation added later is placed
 * and measured against the source (the manifest keeps no UID to check against), so its geometry
 * must be the stored montage's, at full resolution or after the same --max-dim reduction.
 */
import type { MontageManifest } from '../../contracts/montage';
import { InputError } from '../errors';
import { describeGeometry } from '../reorient';
import { downsampledAffine, downsampledDims } from '../resample';
import type { Volume } from '../volume';

const close = (a: readonly number[], b: readonly number[], tolerance: number) => a.every((v, k) => Math.abs(v - b[k]!) <= tolerance);

/** Throws with the difference unless `study` (canonical, full resolution) is the grid `stored` was made from. */
export function checkStoredGrid(stored: Pick<MontageManifest, 'dims' | 'spacing' | 'orientation'>, study: Volume): void {
  const same = study.dims.every((n, a) => n === stored.dims[a]);
  const reduced = downsampledDims(study.dims, Math.max(...stored.dims));
  if (!same && !reduced.every((n, a) => n === stored.dims[a])) {
    throw new InputError(`the study is ${study.dims.join('×')} voxels; the stored dataset's ${stored.dims.join('×')} was not made from it`);
  }
  const affine = same ? study.affine : downsampledAffine(study.affine, study.dims, stored.dims);
  const { spacing, orientation } = describeGeometry(affine);
  const axes = orientation.axes.every((axis, a) => close(axis, stored.orientation.axes[a]!, 1e-5));
  if (!close(spacing, stored.spacing, 1e-4) || !axes || !close(orientation.origin, stored.orientation.origin, 1e-3)) {
    throw new InputError(
      `the study's geometry (spacing ${spacing.join('×')} mm, origin ${orientation.origin.join(', ')}) is not the stored dataset's (spacing ${stored.spacing.join('×')} mm, origin ${stored.orientation.origin.join(', ')})`,
    );
  }
}
