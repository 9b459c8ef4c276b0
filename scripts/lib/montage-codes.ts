import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { PNG } from 'pngjs';
import { locateSlice, type MontageManifest } from '../../contracts/montage';
import type { SegmentationManifest } from '../../contracts/segmentation';

/** A folder's manifest and the codes its pages hold, in voxel order (decoded with pngjs, independent of the browser). */
function decodeFolder<M extends Pick<MontageManifest, 'dims' | 'pages'> & { encoding: { kind: string } }>(
  dir: string,
): { manifest: M; codes: Uint8Array | Uint16Array } {
  const manifest = JSON.parse(readFileSync(join(dir, 'manifest.json'), 'utf8')) as M;
  return {
    manifest,
    codes: codesOfPages(
      manifest,
      manifest.pages.map((p) => readFileSync(join(dir, p.file))),
    ),
  };
}

/** The codes a montage folder holds. */
export const decodeCodes = (dir: string) => decodeFolder<MontageManifest>(dir);

/** The label codes of a segmentation folder (a montage's `labels/K`). */
export const decodeLabels = (dir: string) => decodeFolder<SegmentationManifest>(dir);

/** The codes of a montage or a segmentation from its manifest and its pages' PNG bytes (in the manifest's order). */
export function codesOfPages(
  manifest: Pick<MontageManifest, 'dims' | 'pages'> & { encoding: { kind: string } },
  files: readonly Uint8Array[],
): Uint8Array | Uint16Array {
  const [nx, ny, nz] = manifest.dims;
  const sixteen = manifest.encoding.kind === 'gray16' || manifest.encoding.kind === 'label16';
  // 16-bit gray pages as their 16-bit samples (pngjs would otherwise scale them to bytes).
  const pages = files.map((bytes) => PNG.sync.read(Buffer.from(bytes), { skipRescale: true }));
  const codes = sixteen ? new Uint16Array(nx * ny * nz) : new Uint8Array(nx * ny * nz);
  for (let z = 0; z < nz; z++) {
    const { page, x: x0, y: y0 } = locateSlice(manifest, z);
    const png = pages[page]!;
    for (let y = 0; y < ny; y++)
      for (let x = 0; x < nx; x++) {
        const o = ((y0 + y) * png.width + x0 + x) * 4;
        codes[z * nx * ny + y * nx + x] = png.depth === 16 || !sixteen ? png.data[o]! : png.data[o]! * 256 + png.data[o + 1]!;
      }
  }
  return codes;
}
