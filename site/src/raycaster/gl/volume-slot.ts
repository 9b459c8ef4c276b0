/**
 * The renderer's one volume on the GPU: its slab textures, gradient and brick textures, the shader
 * inputs fixed for its life, and the transfer function's tables for it, built and uploaded when
 * stale. Adopting a new volume frees the last one's textures.
 */
import { volumeGradients } from '../gradients';
import type { GpuLimits, VolumePlan } from '../limits';
import { brickRanges, type BrickRanges } from '../occupancy';
import { volumeShaderInputs, type Defines, type UniformValue } from '../shader-inputs';
import { buildTfTables, type LabelOccupancy, type TfTables } from '../tf-tables';
import { TABLE_SIZE, type TransferFunction } from '../transfer-function';
import { allCodes, type LoadedVolume } from '../volume-data';
import type { EntryPass } from './entry-pass';
import { allocateVolume, uploadBricks, uploadTable, uploadVolumeData } from './textures';

/** The GPU side of the current volume: its textures and the brick grid they were built from. */
export interface VolumeOnGpu {
  volume: LoadedVolume;
  plan: VolumePlan;
  /** One texture per slab of the plan. */
  codes: WebGLTexture[];
  gradients: WebGLTexture | null;
  bricks: WebGLTexture | null;
  ranges: BrickRanges;
  /** The shader switches and uniforms that say how the volume is held (slabs, gradients): fixed for its life. */
  defines: Defines;
  uniforms: Record<string, UniformValue>;
  /** Tables of the current TF for this volume and step; null when they need building again. */
  tables: TfTables | null;
}

/** Where the tables go: the pre-integrated and post-classification textures, and the entry pass's faces. */
export interface TableTargets {
  preintTexture: WebGLTexture;
  postTexture: WebGLTexture;
  entryPass: EntryPass;
}

export interface VolumeSlot {
  readonly current: VolumeOnGpu | null;
  /** What the user is told about the current volume (reduced to fit), or null. */
  readonly notice: string | null;
  /** A volume on the GPU; its brick ranges as they were folded during its upload, or made here from its codes. */
  adopt(volume: LoadedVolume, plan: VolumePlan, textures: WebGLTexture[], notice: string | null, ranges?: BrickRanges): void;
  /** A volume held in JavaScript, put on the GPU as it is (never reduced) under these limits. */
  adoptData(volume: LoadedVolume, limits: GpuLimits, notice: string | null): void;
  /** The TF's tables for the current volume at this step (and the bricks a segmentation shown in 3D occupies), built and uploaded when stale. */
  tablesOf(gpu: VolumeOnGpu, tf: TransferFunction, stepVoxels: number, labels?: () => LabelOccupancy | null): TfTables;
  /** The tables need building again (a new TF or step). */
  staleTables(): void;
  /** The precomputed gradients, made on first use. */
  gradients(gpu: VolumeOnGpu): Uint8Array;
  /** Bytes of GPU memory the volume holds: its slabs, gradients and brick grid. */
  bytes(): number;
  release(): void;
}

export function createVolumeSlot(gl: WebGL2RenderingContext, targets: TableTargets): VolumeSlot {
  let current: VolumeOnGpu | null = null;
  let notice: string | null = null;
  const release = () => {
    if (current) for (const t of [...current.codes, current.gradients, current.bricks]) if (t) gl.deleteTexture(t);
    current = null;
  };
  const adopt = (volume: LoadedVolume, plan: VolumePlan, codes: WebGLTexture[], message: string | null, ranges?: BrickRanges) => {
    release();
    current = {
      volume,
      plan,
      codes,
      gradients: null,
      bricks: null,
      ranges: ranges ?? brickRanges({ dims: volume.dims, codes: allCodes(volume) }),
      tables: null,
      ...volumeShaderInputs(volume, plan),
    };
    notice = message;
  };
  return {
    get current() {
      return current;
    },
    get notice() {
      return notice;
    },
    adopt,
    adoptData(volume, limits, message) {
      const codeMax = volume.sixteenBit ? 65535 : 255;
      const { plan, textures } = allocateVolume(gl, volume.dims, volume.sixteenBit, limits);
      if (plan.factor !== 1) throw new Error('a volume given as data must fit the GPU as it is');
      uploadVolumeData(gl, textures, plan.slabs, { dims: volume.dims, codes: allCodes(volume), codeMax });
      adopt(volume, plan, textures, message);
    },
    tablesOf(gpu, tf, stepVoxels, labels) {
      if (gpu.tables) return gpu.tables;
      const tables = buildTfTables(tf, gpu.volume, stepVoxels, gpu.ranges, labels?.() ?? null);
      uploadTable(gl, targets.preintTexture, TABLE_SIZE, TABLE_SIZE, tables.preintegrated);
      uploadTable(gl, targets.postTexture, TABLE_SIZE, 1, tables.post);
      gpu.bricks = uploadBricks(gl, gpu.bricks, gpu.ranges.counts, tables.distance);
      targets.entryPass.setFaces(tables.faces);
      return (gpu.tables = tables);
    },
    staleTables() {
      if (current) current.tables = null;
    },
    gradients(gpu) {
      return volumeGradients(gpu.volume);
    },
    bytes() {
      if (!current) return 0;
      const { dims, sixteenBit } = current.volume;
      const slabVoxels = current.plan.slabs.reduce((n, slab) => n + dims[0] * dims[1] * slab.count, 0);
      const bricks = current.bricks ? current.ranges.counts[0] * current.ranges.counts[1] * current.ranges.counts[2] : 0;
      return slabVoxels * (sixteenBit ? 2 : 1) + (current.gradients ? dims[0] * dims[1] * dims[2] * 4 : 0) + bricks;
    },
    release,
  };
}
