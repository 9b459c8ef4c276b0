// Reads a converter output back: PNG pages (decoded with pngjs, an independent codec) into page
// codes per voxel, then physical values through the manifest's value mapping.
import type { MontageManifest } from '../../../contracts/montage';
import { decodeCodes } from '../../../scripts/lib/montage-codes';

export interface Decoded {
  manifest: MontageManifest;
  codes: Float64Array;
  physical: Float64Array;
  /** World (RAS mm) position of voxel (x, y, z) as the manifest states it. */
  world(x: number, y: number, z: number): [number, number, number];
}

export function decodeMontage(dir: string): Decoded {
  const { manifest, codes: stored } = decodeCodes(dir);
  const codes = Float64Array.from(stored);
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
