import { expect, test, type Page } from '@playwright/test';
import type { SyntheticSpec } from '../../site/src/scripts/lab';
import { openLab } from './lab';

const BONE: SyntheticSpec['tf'] = [
  { value: 0, r: 0, g: 0, b: 0, a: 0 },
  { value: 0.25, r: 0.9, g: 0.5, b: 0.3, a: 0 },
  { value: 0.45, r: 1, g: 0.85, b: 0.6, a: 0.35 },
  { value: 1, r: 1, g: 1, b: 1, a: 0.9 },
];

const compare = (page: Page, spec: SyntheticSpec) => page.evaluate((s) => window.tesseraLab.compare(s), spec);

/** At least 99 % of pixels within 2/255 per channel, or a PSNR of at least 40 dB. */
function expectMatch(result: { withinTolerance: number; psnr: number; covered: number }) {
  expect(result.covered, 'the volume covers part of the image').toBeGreaterThan(0.05);
  expect(result.withinTolerance >= 0.99 || result.psnr >= 40, `within ${result.withinTolerance}, PSNR ${result.psnr}`).toBe(true);
}

test.describe('raycaster against the CPU reference', () => {
  test.beforeEach(async ({ page }) => openLab(page));

  const base: SyntheticSpec = { pattern: 'shell', dims: [40, 36, 32], tf: BONE };
  const cases: Array<[string, Partial<SyntheticSpec>]> = [
    ['composite, pre-integrated, lit', {}],
    ['composite, unlit', { params: { lighting: { enabled: false, ambient: 0.2, diffuse: 0.8, specular: 0.2, shininess: 20 } } }],
    ['composite, post-classification', { params: { classification: 'post' } }],
    ['MIP', { pattern: 'ramp', params: { mode: 'mip' } }],
    ['MinIP', { pattern: 'ramp', params: { mode: 'minip' } }],
    ['average', { pattern: 'ramp', params: { mode: 'average' } }],
    ['clip box', { params: { clip: { min: [0.2, 0, 0.1], max: [0.8, 0.7, 1], plane: null } } }],
    ['clip plane', { params: { clip: { min: [0, 0, 0], max: [1, 1, 1], plane: { normal: [0.6, 0.3, -0.74], distance: 0.1 } } } }],
    ['anisotropic spacing, seen from the left', { spacing: [0.7, 1.2, 2.5], view: 'left' }],
    ['16-bit volume, orthographic, from above', { sixteenBit: true, view: 'superior', projection: 'orthographic' }],
    ['half a voxel step', { params: { stepVoxels: 0.5 } }],
  ];
  for (const [name, change] of cases) {
    test(name, async ({ page }) => {
      expectMatch(await compare(page, { ...base, ...change, params: { ...base.params, ...change.params } }));
    });
  }
});

test.describe('raycaster properties', () => {
  test.beforeEach(async ({ page }) => openLab(page));

  test('empty-space skipping changes no pixel beyond the tolerance', async ({ page }) => {
    // The shell and ball (bricks everywhere), and the off-centre ball alone (a small occupied box).
    const ballOnly: SyntheticSpec['tf'] = [
      { value: 0, r: 0, g: 0, b: 0, a: 0 },
      { value: 0.6, r: 1, g: 0.8, b: 0.6, a: 0 },
      { value: 1, r: 1, g: 1, b: 1, a: 0.9 },
    ];
    // Oblique, orthographic, and zoomed until the eye is inside the shell's wall (rays then start
    // without the rasterised entry, which needs every occupied face in front of the eye), also
    // with the eye's side clipped away (the faces of the bricks the clip box cuts are still drawn).
    const cases: Array<[SyntheticSpec['tf'], Partial<SyntheticSpec>]> = [
      [BONE, {}],
      [ballOnly, {}],
      [ballOnly, { view: 'left' }],
      [BONE, { orbit: [0.7, -0.5] }],
      [ballOnly, { view: 'posterior', projection: 'orthographic', orbit: [-0.4, 0.9] }],
      [BONE, { orbit: [0.3, 0.2], zoom: 11 }],
      [BONE, { orbit: [0.3, 0.2], zoom: 8, params: { clip: { min: [0, 0, 0], max: [1, 0.45, 1], plane: null } } }],
    ];
    for (const [tf, change] of cases) {
      const spec: SyntheticSpec = { pattern: 'shell', dims: [48, 48, 48], tf, ...change };
      const [on, off] = await page.evaluate(
        (s) => [
          window.tesseraLab.gpu({ ...s, params: { ...s.params, emptySpaceSkipping: true } }),
          window.tesseraLab.gpu({ ...s, params: { ...s.params, emptySpaceSkipping: false } }),
        ],
        spec,
      );
      let worst = 0;
      for (let i = 0; i < on.length; i++) worst = Math.max(worst, Math.abs(on[i]! - off[i]!));
      expect(worst).toBeLessThanOrEqual(2);
      expect(on.some((v) => v > 0)).toBe(true);
    }
  });

  test('a whole shininess that stays the same gets its own program, which renders as the reference does', async ({ page }) => {
    const lighting = { enabled: true, ambient: 0.1, diffuse: 0.5, specular: 1, shininess: 5 };
    const spec: SyntheticSpec = { pattern: 'shell', dims: [40, 36, 32], tf: BONE, params: { lighting } };
    const first = await compare(page, spec);
    expect(first.program).toContain('SHININESS=0');
    expectMatch(first);
    for (const shininess of [5, 37]) {
      const settled = await compare(page, { ...spec, params: { lighting: { ...lighting, shininess } }, frames: 4 });
      expect(settled.program).toContain(`SHININESS=${shininess}`);
      expectMatch(settled);
    }
    // A shininess that is not whole keeps pow.
    const fraction = await compare(page, { ...spec, params: { lighting: { ...lighting, shininess: 2.5 } }, frames: 4 });
    expect(fraction.program).toContain('SHININESS=0');
    expectMatch(fraction);
  });

  test('a one-unit step in a 16-bit volume changes the rendered output', async ({ page }) => {
    // A TF that is steep around the shell's values, in normalised units of 16-bit codes.
    const steep: SyntheticSpec['tf'] = [
      { value: 0, r: 1, g: 1, b: 1, a: 0 },
      { value: 30000 / 65535, r: 1, g: 1, b: 1, a: 0 },
      { value: 30010 / 65535, r: 1, g: 1, b: 1, a: 1 },
    ];
    const spec: SyntheticSpec = {
      pattern: 'shell',
      dims: [24, 24, 24],
      sixteenBit: true,
      tf: steep,
      params: { mode: 'mip', window: [30000 / 65535, 30040 / 65535] },
    };
    const [a, b] = await page.evaluate((s) => [window.tesseraLab.gpu(s), window.tesseraLab.gpu({ ...s, offset: 1 })], spec);
    expect(a.some((v, i) => v !== b[i])).toBe(true);
  });

  test('pre-integration beats post-classification at one sample per voxel on a sharp TF', async ({ page }) => {
    const sharp: SyntheticSpec['tf'] = [
      { value: 0, r: 0, g: 0, b: 0, a: 0 },
      { value: 0.5, r: 1, g: 0.8, b: 0.5, a: 0 },
      { value: 0.52, r: 1, g: 0.8, b: 0.5, a: 0.8 },
      { value: 0.56, r: 1, g: 0.8, b: 0.5, a: 0 },
    ];
    const quality = await page.evaluate((s) => window.tesseraLab.classificationQuality(s), {
      pattern: 'smooth',
      dims: [32, 32, 32],
      tf: sharp,
      params: { lighting: { enabled: false, ambient: 1, diffuse: 0, specular: 0, shininess: 1 } },
    } as SyntheticSpec);
    console.log(
      `PSNR against a 16x finer step: pre-integrated ${quality.preintegrated.toFixed(2)} dB, post-classified ${quality.post.toFixed(2)} dB`,
    );
    expect(quality.preintegrated).toBeGreaterThan(quality.post);
  });

  test('rebuilds the classification tables in a few milliseconds', async ({ page }) => {
    const ms = await page.evaluate((s) => window.tesseraLab.tableRebuildMs(s), {
      pattern: 'shell',
      dims: [16, 16, 16],
      tf: BONE,
    } as SyntheticSpec);
    expect(ms).toBeLessThan(1000);
  });
});

test.describe('volumes held in several textures', () => {
  test.beforeEach(async ({ page }) => openLab(page));

  test('a segmentation over a volume split into slabs is folded along y the same way, and draws as over the unsplit one', async ({
    page,
  }) => {
    // 64 slices in slabs of 17: the label texture lays four slabs of z side by side along y.
    // Gradients from the shader both ways, as in the test below.
    const spec: SyntheticSpec = {
      pattern: 'shell',
      dims: [40, 36, 64],
      sixteenBit: true,
      tf: BONE,
      size: [120, 120],
      labels: true,
      limits: { gradients: 'shader' },
    };
    for (const plane of ['coronal', 'sagittal'] as const) {
      const result = await page.evaluate(
        ([s, p]) => window.tesseraLab.split(s, { maxTextureBytes: 40 * 36 * 17 * 2 }, { plane: p, crosshair: [20, 18, 32] }),
        [spec, plane] as const,
      );
      expect(result.slabs.length).toBe(4);
      expect(result.labelFolds).toEqual([1, 4]);
      expect(result.coloured, `${plane} slice`).toBeGreaterThan(0.05);
      expect(result.frame.withinTolerance, '3D view').toBeGreaterThanOrEqual(0.999);
      expect(result.slice.withinTolerance, `${plane} slice`).toBeGreaterThanOrEqual(0.999);
    }
  });

  test('a volume split into slabs renders, lit and in slices, as the unsplit one does: no seam at the borders', async ({ page }) => {
    // 40×36×64 16-bit voxels are 184 KB; a 64 KB texture limit splits them into 4 slabs of 17 slices sharing their borders.
    for (const [view, plane] of [
      ['anterior', 'coronal'],
      ['left', 'sagittal'],
    ] as const) {
      // Lit with gradients from the shader both ways (they then read the slabs too).
      const spec: SyntheticSpec = {
        pattern: 'shell',
        dims: [40, 36, 64],
        sixteenBit: true,
        tf: BONE,
        view,
        size: [120, 120],
        limits: { gradients: 'shader' },
      };
      const result = await page.evaluate(
        ([s, p]) => window.tesseraLab.split(s, { maxTextureBytes: 40 * 36 * 17 * 2 }, { plane: p, crosshair: [20, 18, 32] }),
        [spec, plane] as const,
      );
      expect(result.wholeSlabs).toEqual([{ first: 0, count: 64 }]);
      expect(result.slabs.length).toBe(4);
      expect(result.program).toContain('SLABS=4');
      expect(result.covered).toBeGreaterThan(0.05);
      // The same fetches with the same weights: equal to within rounding.
      expect(result.frame.withinTolerance, `3D view from ${view}`).toBeGreaterThanOrEqual(0.999);
      expect(result.slice.withinTolerance, `${plane} slice`).toBeGreaterThanOrEqual(0.999);
    }
  });

  test('gradients taken in the shader light the volume as the precomputed ones do', async ({ page }) => {
    const base: SyntheticSpec = { pattern: 'shell', dims: [40, 36, 32], tf: BONE, size: [120, 120] };
    const result = await page.evaluate((s) => {
      const texture = window.tesseraLab.gpu({ ...s, limits: { gradients: 'texture' } });
      const shader = window.tesseraLab.gpu({ ...s, limits: { gradients: 'shader' } });
      const unlit = window.tesseraLab.gpu({
        ...s,
        params: { lighting: { enabled: false, ambient: 0.2, diffuse: 0.8, specular: 0.2, shininess: 20 } },
      });
      const diff = (a: number[], b: number[]) => a.reduce((n, v, i) => n + Math.abs(v - b[i]!), 0) / a.length;
      return { shaderVsTexture: diff(shader, texture), unlitVsTexture: diff(unlit, texture) };
    }, base);
    // Precomputed directions are rounded to bytes; the shader's are exact: close, and far closer than no lighting.
    expect(result.shaderVsTexture).toBeLessThan(1.5);
    expect(result.unlitVsTexture).toBeGreaterThan(4 * result.shaderVsTexture);
  });
});

test('a renderer on a lost context says the context was lost, not that a shader failed to compile', async ({ page }) => {
  await openLab(page);
  const result = await page.evaluate(() => window.tesseraLab.rendererOnLostContext());
  expect(result).toEqual({
    name: 'ContextLostError',
    message: expect.stringMatching(/^the graphics context was lost \(the device may be out of graphics memory\)/),
  });
});
