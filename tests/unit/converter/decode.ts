// Reads a converter output back: PNG pages (decoded with pngjs, an independent codec) into page
// codes per voxel, then physical values through the manifest's value mapping.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { PNG } from 'pngjs';
import { locateSlice, type MontageManifest } from '../../../contracts/montage';

export interface Decoded {
  manifest: MontageManifest;
  codes: Float64Array;
  physical: Float64Array;
  /** World (RAS mm) position of voxel (x, y, z) as the manifest states it. */
  world(x: number, y: number, z: number): [number, number, number];
}

export function decodeMontage(dir: string): Decoded {
  const manifest = JSON.parse(readFileSync(join(dir, 'manifest.json'), 'utf8')) as MontageManifest;
  const [nx, ny, nz] = manifest.dims;
  const pages = manifest.pages.map((p) => PNG.sync.read(readFileSync(join(dir, p.file))));
  const codes = new Float64Array(nx * ny * nz);
  for (let z = 0; z < nz; z++) {
    const { page, x: x0, y: y0 } = locateSlice(manifest, z);
    const png = pages[page]!;
    for (let y = 0; y < ny; y++) {
      for (let x = 0; x < nx; x++) {
        const o = ((y0 + y) * png.width + (x0 + x)) * 4;
        codes[z * nx * ny + y * nx + x] = manifest.encoding.kind === 'gray16' ? png.data[o]! * 256 + png.data[o + 1]! : png.data[o]!;
      }
    }
  }
  const physical = codes.map((c) => c * manifest.value.slope + manifest.value.intercept);
  const { axes, origin } = manifest.orientation;
  const world = (x: number, y: number, z: number) =>
    [0, 1, 2].map(
      (r) =>
        origin[r]! +
        axes[0]![r]! * manifest.spacing[0] * x +
        axes[1]![r]! * manifest.spacing[1] * y +
        axes[2]![r]! * manifest.spacing[2] * z,
    ) as [number, number, number];
  return { manifest, codes, physical, world };
}
