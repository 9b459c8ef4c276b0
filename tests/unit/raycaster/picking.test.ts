import { describe, expect, it } from 'vitest';
import { clipToObject, extentMm, orbit, rayThrough, standardView } from '../../../site/src/raycaster/camera';
import { objectToVoxel, pickSurface } from '../../../site/src/raycaster/picking';
import { DEFAULT_PARAMS } from '../../../site/src/raycaster/render-params';
import { TABLE_SIZE } from '../../../site/src/raycaster/transfer-function';
import { arrayReader, syntheticVolume, type CodeReader } from '../../../site/src/raycaster/volume-data';

// A ball of radius 12 mm in a 40 mm cube (1 mm voxels), bright inside, air outside.
const RADIUS = 12;
const ball = syntheticVolume([40, 40, 40], [1, 1, 1], 255, (x, y, z) => (Math.hypot(x - 19.5, y - 19.5, z - 19.5) <= RADIUS ? 255 : 0));
// Its codes read as the GPU's are, a box at a time; the boxes read are counted.
const boxes: number[] = [];
const counted: CodeReader = {
  box(from, to) {
    boxes.push((to[0]! - from[0]! + 1) * (to[1]! - from[1]! + 1) * (to[2]! - from[2]! + 1));
    return arrayReader(ball.codes, ball.dims).box(from, to);
  },
};
const volume = { ...ball, reader: counted };
/** Opaque above half the range, transparent below (an opacity-corrected table as the renderer builds it). */
const post = new Float32Array(TABLE_SIZE * 4);
for (let i = 0; i < TABLE_SIZE; i++) post[4 * i + 3] = i / (TABLE_SIZE - 1) > 0.5 ? 1 : 0;
const params = { ...structuredClone(DEFAULT_PARAMS), jitter: false };

describe('3D picking', () => {
  it('lands on the ball’s surface within one voxel of the analytic point, from any side', () => {
    const centre = extentMm(volume).map((e) => e / 2);
    for (const camera of [standardView('anterior'), orbit(standardView('left', 'orthographic'), 0.4, -0.3), standardView('superior')]) {
      for (const [x, y] of [
        [0, 0],
        [0.15, -0.1],
        [-0.2, 0.12],
      ] as const) {
        const hit = pickSurface(volume, camera, params, post, 4 / 3, x, y)!;
        expect(hit, `${x}, ${y}`).not.toBeNull();
        // The analytic first intersection of the same ray with the sphere.
        const ray = rayThrough(clipToObject(camera, volume, 4 / 3), x, y);
        const oc = [0, 1, 2].map((a) => ray.origin[a]! - centre[a]!);
        const b = oc.reduce((s, v, a) => s + v * ray.direction[a]!, 0);
        const c = oc.reduce((s, v) => s + v * v, 0) - RADIUS * RADIUS;
        const t = -b - Math.sqrt(b * b - c);
        const expected = [0, 1, 2].map((a) => ray.origin[a]! + t * ray.direction[a]!);
        expect(Math.hypot(...hit.map((v, a) => v - expected[a]!))).toBeLessThan(1);
      }
    }
  });

  it('misses when the ray passes beside the ball or the transfer function shows nothing', () => {
    const camera = standardView('anterior');
    expect(pickSurface(volume, camera, params, post, 1, 0.9, 0.9)).toBeNull();
    expect(pickSurface(volume, camera, params, new Float32Array(TABLE_SIZE * 4), 1, 0, 0)).toBeNull();
  });

  it('reads only the voxels around the ray, and only until it meets the surface', () => {
    boxes.length = 0;
    expect(pickSurface(volume, standardView('anterior'), params, post, 1, 0, 0)).not.toBeNull();
    const read = boxes.reduce((n, b) => n + b, 0);
    expect(read).toBeGreaterThan(0);
    expect(read).toBeLessThan(40 * 40 * 40 * 0.01);
    // A ray that meets nothing reads along its whole length, still a thin box at a time.
    boxes.length = 0;
    expect(pickSurface(volume, standardView('anterior'), params, new Float32Array(TABLE_SIZE * 4), 1, 0, 0)).toBeNull();
    expect(boxes.length).toBeGreaterThan(1);
    expect(Math.max(...boxes)).toBeLessThan(40 * 40 * 40 * 0.01);
  });

  it('respects the clip box: with the front half clipped away it lands on the cut face', () => {
    const clipped = {
      ...params,
      clip: { min: [0, 0, 0] as [number, number, number], max: [1, 0.5, 1] as [number, number, number], plane: null },
    };
    const hit = pickSurface(volume, standardView('anterior'), clipped, post, 1, 0, 0)!;
    expect(Math.abs(hit[1] - 20)).toBeLessThan(1);
    expect(objectToVoxel(volume, hit)[1]).toBeCloseTo(hit[1] - 0.5, 12);
  });
});
