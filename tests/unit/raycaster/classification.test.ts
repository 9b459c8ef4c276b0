import { describe, expect, it } from 'vitest';
import { occupancy } from '../../../site/src/raycaster/occupancy';
import { postClassTable, preintegrationTable } from '../../../site/src/raycaster/preintegration';
import { evaluate, greyRamp, normalise, sampleTable, TABLE_SIZE } from '../../../site/src/raycaster/transfer-function';

const tf = [
  { value: -1000, r: 0, g: 0, b: 0, a: 0 },
  { value: 200, r: 1, g: 0.5, b: 0.25, a: 0 },
  { value: 300, r: 1, g: 1, b: 1, a: 0.8 },
];

describe('transfer functions', () => {
  it('interpolate linearly between points and clamp beyond the ends', () => {
    expect(evaluate(tf, 250)).toEqual([1, 0.75, 0.625, 0.4]);
    expect(evaluate(tf, -5000)).toEqual([0, 0, 0, 0]);
    expect(evaluate(tf, 9000)).toEqual([1, 1, 1, 0.8]);
  });

  it('are sampled over the volume’s physical range', () => {
    const table = sampleTable(tf, { min: -1000, max: 3000 });
    expect(table.length).toBe(TABLE_SIZE * 4);
    expect(table[3]).toBe(0);
    expect(table[4 * (TABLE_SIZE - 1) + 3]).toBeCloseTo(0.8, 6);
  });

  it('refuse bad points and sort the rest', () => {
    expect(() => normalise([{ value: NaN, r: 0, g: 0, b: 0, a: 0 }])).toThrow();
    expect(() => normalise([{ value: 0, r: 2, g: 0, b: 0, a: 0 }])).toThrow();
    expect(normalise([...greyRamp(5, 10)].reverse()).map((p) => p.value)).toEqual([5, 10]);
  });
});

describe('classification tables', () => {
  const table = sampleTable(tf, { min: -1000, max: 1000 });
  const n = TABLE_SIZE;

  it('pre-integration equals opacity-corrected post-classification on the diagonal', () => {
    for (const d of [0.5, 1, 2]) {
      const pre = preintegrationTable(table, d);
      const post = postClassTable(table, d);
      for (const i of [0, 100, 200, 255])
        for (let ch = 0; ch < 4; ch++) expect(pre[4 * (i * n + i) + ch]).toBeCloseTo(post[4 * i + ch]!, 6);
    }
  });

  it('is symmetric in front and back, within 0..1, and colour never exceeds opacity', () => {
    const pre = preintegrationTable(table, 1);
    for (const [f, b] of [
      [10, 240],
      [150, 170],
      [200, 201],
    ]) {
      for (let ch = 0; ch < 4; ch++) expect(pre[4 * (b! * n + f!) + ch]).toBeCloseTo(pre[4 * (f! * n + b!) + ch]!, 6);
      const a = pre[4 * (b! * n + f!) + 3]!;
      expect(a).toBeGreaterThanOrEqual(0);
      expect(a).toBeLessThanOrEqual(1);
      for (let ch = 0; ch < 3; ch++) expect(pre[4 * (b! * n + f!) + ch]).toBeLessThanOrEqual(a + 1e-6);
    }
  });

  it('sees a thin opaque band between two transparent samples, which post-classification misses', () => {
    const band = sampleTable(
      [
        { value: 0, r: 1, g: 1, b: 1, a: 0 },
        { value: 0.49, r: 1, g: 1, b: 1, a: 0 },
        { value: 0.5, r: 1, g: 1, b: 1, a: 0.9 },
        { value: 0.51, r: 1, g: 1, b: 1, a: 0 },
      ],
      { min: 0, max: 1 },
    );
    const pre = preintegrationTable(band, 1);
    const post = postClassTable(band, 1);
    const lo = Math.round(0.3 * (n - 1));
    const hi = Math.round(0.7 * (n - 1));
    expect(post[4 * lo + 3]).toBe(0);
    expect(post[4 * hi + 3]).toBe(0);
    expect(pre[4 * (hi * n + lo) + 3]).toBeGreaterThan(0.005);
  });

  it('corrects opacity for the step: two half steps make one full step', () => {
    const half = postClassTable(table, 0.5);
    const full = postClassTable(table, 1);
    const i = 230;
    const a = half[4 * i + 3]!;
    expect(1 - (1 - a) * (1 - a)).toBeCloseTo(full[4 * i + 3]!, 6);
  });

  it('tells bricks whose entries are all transparent from those with some opacity', () => {
    // Two bricks over codes 0..100 and 0..255 of an 8-bit volume (entries 0..100 and 0..255).
    const ranges = { counts: [2, 1, 1] as [number, number, number], min: Uint16Array.from([0, 0]), max: Uint16Array.from([100, 255]) };
    expect(Array.from(occupancy(ranges, table, 255))).toEqual([0, 1]);
  });
});

describe('visibleRange', () => {
  it('spans the table entries with opacity, one entry of margin each side, and says when none has any', async () => {
    const { visibleRange } = await import('../../../site/src/raycaster/tf-tables');
    const table = new Float32Array(TABLE_SIZE * 4);
    expect(visibleRange(table)).toEqual([2, -1]);
    table[4 * 100 + 3] = 0.5;
    table[4 * 120 + 3] = 0.1;
    expect(visibleRange(table)).toEqual([99 / 255, 121 / 255]);
    table[3] = 1;
    expect(visibleRange(table)[0]).toBe(0);
  });
});
