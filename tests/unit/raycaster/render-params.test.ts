import { describe, expect, it } from 'vitest';
import { SETTLE_FRAMES, settleShininess, stepMm, type ShininessRun } from '../../../site/src/raycaster/render-params';

/** The exponents compiled in over a sequence of frames (shininess, full quality). */
function compiled(frames: Array<[number, boolean]>): number[] {
  let run: ShininessRun = { value: NaN, frames: 0 };
  return frames.map(([n, full]) => {
    const next = settleShininess(run, n, full);
    run = next.run;
    return next.whole;
  });
}

describe('settling the shininess', () => {
  it('compiles a whole exponent in once it has held for more than SETTLE_FRAMES full-quality frames', () => {
    const held = compiled(Array.from({ length: SETTLE_FRAMES + 2 }, () => [20, true]));
    expect(held).toEqual([...Array<number>(SETTLE_FRAMES).fill(0), 20, 20]);
  });

  it('starts again at every change, so a value being dragged keeps pow', () => {
    expect(
      compiled([
        [20, true],
        [21, true],
        [22, true],
        [23, true],
        [24, true],
      ]),
    ).toEqual([0, 0, 0, 0, 0]);
    expect(
      compiled([
        [20, true],
        [20, true],
        [20, true],
        [21, true],
      ]).at(-1),
    ).toBe(0);
  });

  it('leaves reduced-resolution frames out, and keeps pow for exponents that are not whole or out of range', () => {
    expect(
      compiled([
        [20, true],
        [20, false],
        [20, false],
        [20, false],
      ]),
    ).toEqual([0, 0, 0, 0]);
    expect(
      compiled([
        [20, true],
        [20, true],
        [20, false],
        [20, true],
      ]),
    ).toEqual([0, 0, 0, 20]);
    for (const n of [2.5, 0.5, 1024, 5000])
      expect(
        compiled([
          [n, true],
          [n, true],
          [n, true],
          [n, true],
        ]).at(-1),
      ).toBe(0);
    expect(
      compiled([
        [1, true],
        [1, true],
        [1, true],
      ]).at(-1),
    ).toBe(1);
    expect(
      compiled([
        [1023, true],
        [1023, true],
        [1023, true],
      ]).at(-1),
    ).toBe(1023);
  });
});

describe('step length', () => {
  it('is a number of voxels of the finest spacing', () => {
    expect(stepMm({ stepVoxels: 0.5 }, [0.8, 1.2, 3])).toBeCloseTo(0.4);
  });
});
