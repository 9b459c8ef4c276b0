/**
 * A segmentation's label pages fetched (checked against their SHA-256, as the montage's are) and
 * decoded into codes on the grid the renderer holds the volume on: the montage's, or where the
 * volume was box-filtered to fit the device, reduced by the same factor by the most frequent label.
 */
import type { Vec3 } from '../../../contracts/montage';
import type { SegmentationManifest } from '../../../contracts/segmentation';
import { reduceByFactor } from '../../../converter/labels/reduce';
import { pageToCodes } from '../raycaster/page-decode';
import { streamMontagePages, type PageSource } from '../raycaster/dom/loader';
import type { LabelData } from '../raycaster/gl/label-layer';

/** The codes of a segmentation on a grid of `dims` (the montage's, or smaller by an integer factor). */
export async function loadLabels(manifest: SegmentationManifest, pages: PageSource, dims: Vec3): Promise<LabelData> {
  const [nx, ny, nz] = manifest.dims;
  const sixteen = manifest.encoding.kind === 'label16';
  const codes = sixteen ? new Uint16Array(nx * ny * nz) : new Uint8Array(nx * ny * nz);
  await streamMontagePages(manifest, pages, (_, page) => pageToCodes(page, codes, nx * ny), { ranges: false });
  const segments = manifest.segments.length;
  if (dims.every((n, a) => n === manifest.dims[a])) return { dims, codes, sixteen, segments };
  const factor = Math.ceil(nx / dims[0]);
  if (![0, 1, 2].every((a) => Math.ceil(manifest.dims[a]! / factor) === dims[a])) {
    throw new Error(`the segmentation's grid ${manifest.dims.join('×')} does not reduce to the volume's ${dims.join('×')}`);
  }
  return { dims, codes: reduceByFactor(codes, manifest.dims, factor, segments), sixteen, segments };
}
