import { patientToVoxel, screenToPatient, type PatientGeometry } from './slice-geometry';
import { montagePick, normalised, type SliceDraw } from './slice-plan';
import { combineThick, thickPoints, thickSamples } from './thick-slice';
import type { ValueDomain } from './transfer-function';
import { sampleTrilinear, type VolumeData } from './volume-data';

/**
 * The slice views' CPU reference, in float64: the pixels the slice shader should give for a draw
 * of `width`×`height` (RGBA, rows bottom-up as gl.readPixels gives them), and per pixel whether
 * its centre lies within 1e-3 voxel of a voxel border in the plane (where nearest sampling may
 * round either way, so comparisons skip it). A thick slice combines its samples along the normal
 * (thick-slice.ts) on the central plane's pixels. With `labels` (and draw.labels), a segmentation
 * over the grey as slice.frag draws it: the nearest voxel's code, its colour from the table mixed
 * over the grey by the opacity, filled or (outline) only where a neighbouring pixel holds another
 * code (planes only; the montage's outline is not modelled).
 */
export function sliceReference(
  volume: VolumeData & PatientGeometry,
  domain: ValueDomain,
  draw: SliceDraw,
  width: number,
  height: number,
  labels: { codes: ArrayLike<number>; colours: Uint8Array } | null = null,
): { pixels: Uint8Array; border: Uint8Array } {
  const pixels = new Uint8Array(width * height * 4);
  const border = new Uint8Array(width * height);
  const [nx, ny] = volume.dims;
  const codeMax = volume.codeMax;
  const lo = normalised(domain, draw.window[0]);
  const hi = normalised(domain, draw.window[1]);
  const outside = (v: readonly number[]) => v.some((c, a) => c < -0.5 || c > volume.dims[a]! - 0.5);
  /** The index of the voxel nearest a voxel position (clamped to the volume). */
  const nearestIndex = (v: readonly number[]): number => {
    const i = v.map((c, a) => Math.min(volume.dims[a]! - 1, Math.max(0, Math.floor(c + 0.5))));
    return i[0]! + nx * (i[1]! + ny * i[2]!);
  };
  /** The code at a voxel position as the shader samples it: the nearest voxel's, or trilinear. */
  const codeAt = (v: readonly number[]): number => {
    if (draw.nearest) return volume.codes[nearestIndex(v)]!;
    const t = v.map((c, a) => (c + 0.5) / volume.dims[a]!);
    return sampleTrilinear(volume, t[0]!, t[1]!, t[2]!) * codeMax;
  };
  const thick = draw.frame && draw.thick ? thickSamples(volume, draw.frame, draw.thick.mm) : { stepMm: 1, half: 0 };
  /** The voxel position under a pixel centre (x, top from the view's top edge), or null off the montage's tiles. */
  const voxelUnder = (x: number, top: number): number[] | null => {
    if (draw.montage) {
      const hit = montagePick(volume, draw.montage, x, top);
      return hit ? patientToVoxel(volume, hit.patient) : null;
    }
    return patientToVoxel(volume, screenToPatient(draw.frame!, x, top));
  };
  /** The segment code at a voxel position as slice.frag fetches it: the nearest voxel's, 0 outside. */
  const labelAt = (v: readonly number[] | null): number => (!labels || !v || outside(v) ? 0 : labels.codes[nearestIndex(v)]!);
  const labelUnder = (x: number, top: number): number => labelAt(voxelUnder(x, top));
  const overlay = draw.labels && labels ? draw.labels : null;
  for (let row = 0; row < height; row++) {
    for (let x = 0; x < width; x++) {
      const o = 4 * (row * width + x);
      const top = height - row - 0.5;
      const v = voxelUnder(x + 0.5, top);
      pixels[o + 3] = 255;
      if (!v || outside(v)) continue;
      border[row * width + x] = v.some((c) => Math.abs(c + 0.5 - Math.round(c + 0.5)) < 1e-3) ? 1 : 0;
      let code = codeAt(v);
      if (thick.half > 0) {
        // A thick slice: the samples along the normal that lie inside, combined (on the central plane's pixel grid).
        const p = screenToPatient(draw.frame!, x + 0.5, top);
        const inside = thickPoints(draw.frame!, p, thick.stepMm, thick.half)
          .map((q) => patientToVoxel(volume, q))
          .filter((w) => !outside(w));
        code = combineThick(draw.thick!.mode, inside.map(codeAt))!;
      }
      if (draw.raw) {
        const c = Math.round(code);
        pixels.set(codeMax === 255 ? [c, 0, 0] : [c >> 8, c & 255, 0], o);
        continue;
      }
      const grey = Math.min(1, Math.max(0, (code / codeMax - lo) / (hi - lo)));
      const label = overlay ? labelAt(v) : 0;
      const edge =
        !overlay?.outline ||
        [
          [1, 0],
          [-1, 0],
          [0, 1],
          [0, -1],
        ].some(([dx, dy]) => labelUnder(x + 0.5 + dx!, top + dy!) !== label);
      const alpha = label && edge ? (labels!.colours[4 * label + 3]! / 255) * Math.min(1, Math.max(0, overlay!.opacity)) : 0;
      const mixed = [0, 1, 2].map((k) =>
        Math.round((grey * (1 - alpha) + (labels ? labels.colours[4 * label + k]! / 255 : 0) * alpha) * 255),
      );
      pixels.set(mixed, o);
    }
  }
  return { pixels, border };
}
