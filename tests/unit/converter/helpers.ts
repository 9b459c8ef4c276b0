import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll } from 'vitest';
import { rmSync } from 'node:fs';

/** A scratch folder per test file, removed afterwards. */
export function scratch(): (name: string, bytes?: Uint8Array) => string {
  const root = mkdtempSync(join(tmpdir(), 'tessera-montage-test-'));
  afterAll(() => rmSync(root, { recursive: true, force: true }));
  let n = 0;
  return (name, bytes) => {
    const path = join(root, `${n++}-${name}`);
    if (bytes) writeFileSync(path, bytes);
    return path;
  };
}

/** Voxel values equal to their own index (x fastest), so every output voxel says where it came from. */
export function indexVolume(dims: number[]): Uint16Array {
  return Uint16Array.from({ length: dims[0]! * dims[1]! * dims[2]! }, (_, i) => i);
}

/** Source world position of voxel index `index` under a 3×4 affine. */
export function sourceWorld(affine: number[][], dims: number[], index: number): number[] {
  const i = index % dims[0]!;
  const j = Math.floor(index / dims[0]!) % dims[1]!;
  const k = Math.floor(index / (dims[0]! * dims[1]!));
  return [0, 1, 2].map((r) => affine[r]![0]! * i + affine[r]![1]! * j + affine[r]![2]! * k + affine[r]![3]!);
}
