/**
 * What a shader variant is given, as plain data: its compile-time switches and its uniforms' values.
 * The pure planners (frame-plan, slice-plan) decide them; the GL layer (gl/program, gl/uniforms)
 * applies them, so both sides import these types from here and the planners import nothing of gl/.
 */
import type { Vec3 } from '../../../contracts/montage';
import type { LoadedVolume } from './volume-data';
import type { VolumePlan } from './limits';

/** Compile-time switches of a shader variant: each becomes `#define NAME value`. */
export type Defines = Record<string, number | boolean>;

/** One uniform's value, by the GL call that sets it. */
export type UniformValue =
  | { kind: '1i'; value: number }
  | { kind: '1f'; value: number }
  | { kind: '2f'; value: [number, number] }
  | { kind: '3f'; value: Vec3 }
  | { kind: '4f'; value: [number, number, number, number] }
  | { kind: '3i'; value: Vec3 }
  | { kind: 'mat4'; value: Float32Array };

/** The shader switches and uniforms that say how a volume is held (slabs, gradients): fixed for its life on the GPU. */
export function volumeShaderInputs(volume: LoadedVolume, plan: VolumePlan): { defines: Defines; uniforms: Record<string, UniformValue> } {
  const { dims, spacing, sixteenBit } = volume;
  const slab = (i: number, key: 'first' | 'count') => plan.slabs[i]?.[key] ?? 1;
  const four = (key: 'first' | 'count'): UniformValue => ({ kind: '4f', value: [slab(0, key), slab(1, key), slab(2, key), slab(3, key)] });
  return {
    defines: { SLABS: plan.slabs.length, GRADIENT_TEXTURE: plan.gradients === 'texture' },
    uniforms: {
      uSlabFirst: four('first'),
      uSlabCount: four('count'),
      uVolumeDims: { kind: '3i', value: dims },
      uVoxelTS: { kind: '3f', value: dims.map((n) => 1 / n) as Vec3 },
      uGradientScale: { kind: '3f', value: spacing.map((mm) => 1 / (2 * mm)) as Vec3 },
      // Less than half a code's difference between the two neighbours counts as no gradient.
      uFlatGradient: { kind: '1f', value: 0.5 / (sixteenBit ? 65535 : 255) / (2 * Math.max(...spacing)) },
    },
  };
}
