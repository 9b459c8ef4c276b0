import { expect, test, type Page } from '@playwright/test';
import type { SliceSpec } from '../../site/src/scripts/lab';
import { openLab } from './lab';

const slice = (page: Page, spec: SliceSpec) => page.evaluate((s) => window.tesseraLab.slice(s), spec);
type Result = Awaited<ReturnType<typeof slice>>;

/** Per pixel (skipping those on voxel borders), the largest difference of the code or grey against the CPU reference. */
function worst(r: Result, decode: (p: number[], i: number) => number): { max: number; compared: number } {
  let max = 0;
  let compared = 0;
  for (let i = 0; i < r.width * r.height; i++) {
    if (r.border[i]) continue;
    compared++;
    max = Math.max(max, Math.abs(decode(r.gpu, i) - decode(r.cpu, i)));
  }
  return { max, compared };
}
const code8 = (p: number[], i: number) => p[4 * i]!;
const code16 = (p: number[], i: number) => p[4 * i]! * 256 + p[4 * i + 1]!;

// Anisotropic, oblique crosshair positions, each plane; views sized so pixels fall between voxel borders.
const base = { pattern: 'shell', dims: [40, 36, 24], spacing: [0.9, 1.1, 2.2], crosshair: [17, 20, 9] } satisfies Partial<SliceSpec>;

test.describe('slice views against the CPU reference', () => {
  test.beforeEach(async ({ page }) => openLab(page));

  for (const plane of ['axial', 'coronal', 'sagittal', 'slices'] as const) {
    test(`${plane}: nearest sampling gives the stored code exactly, 8- and 16-bit`, async ({ page }) => {
      for (const sixteenBit of [false, true]) {
        const r = await slice(page, { ...base, plane, sixteenBit, nearest: true, raw: true, size: [131, 97] });
        const w = worst(r, sixteenBit ? code16 : code8);
        expect(w.compared, 'most pixels are compared').toBeGreaterThan(0.5 * r.width * r.height);
        expect(w.max, `${sixteenBit ? 16 : 8}-bit`).toBe(0);
      }
    });
  }

  test('a segmentation over the grey matches the reference in each plane and the montage, filled and outlined', async ({ page }) => {
    const channel = (k: number) => (p: number[], i: number) => p[4 * i + k]!;
    const chroma = (p: number[], i: number) =>
      Math.max(p[4 * i]!, p[4 * i + 1]!, p[4 * i + 2]!) - Math.min(p[4 * i]!, p[4 * i + 1]!, p[4 * i + 2]!);
    for (const plane of ['axial', 'coronal', 'sagittal', 'slices'] as const) {
      for (const labels of plane === 'slices' ? (['fill'] as const) : (['fill', 'outline'] as const)) {
        const r = await slice(page, { ...base, plane, nearest: true, labels, size: [131, 97] });
        const coloured = Array.from({ length: r.width * r.height }, (_, i) => chroma(r.gpu, i) > 60).filter(Boolean).length;
        expect(coloured / (r.width * r.height), `${plane} ${labels}: segments drawn`).toBeGreaterThan(labels === 'fill' ? 0.03 : 0.005);
        for (const k of [0, 1, 2]) expect(worst(r, channel(k)).max, `${plane} ${labels}, channel ${k}`).toBeLessThanOrEqual(1);
      }
    }
  });

  test('trilinear sampling is within one code of the reference (16-bit), and the window within 1/255', async ({ page }) => {
    for (const plane of ['axial', 'coronal', 'sagittal'] as const) {
      const r = await slice(page, {
        ...base,
        pattern: 'smooth',
        plane,
        sixteenBit: true,
        nearest: false,
        raw: true,
        size: [120, 90],
        zoom: 1.3,
      });
      expect(worst(r, code16).max, plane).toBeLessThanOrEqual(1);
      const grey = await slice(page, { ...base, plane, sixteenBit: true, nearest: true, window: [0.2, 0.7], size: [120, 90] });
      expect(worst(grey, code8).max, `${plane} window`).toBeLessThanOrEqual(1);
    }
    const grey8 = await slice(page, { ...base, plane: 'axial', nearest: true, window: [0.1, 0.35], size: [120, 90] });
    expect(worst(grey8, code8).max).toBeLessThanOrEqual(1);
  });

  test('thick slices: MIP and MinIP give the stored codes’ maximum and minimum through the slab exactly, the mean within one code, the window within 1/255', async ({
    page,
  }) => {
    // Crosshairs near an edge too, so some of a slab's samples fall outside the volume.
    for (const [plane, crosshair] of [
      ['axial', [17, 20, 1]],
      ['coronal', [17, 20, 9]],
      ['sagittal', [37, 20, 9]],
    ] as const) {
      for (const sixteenBit of [false, true]) {
        for (const mode of ['mip', 'minip', 'average'] as const) {
          const spec = {
            ...base,
            plane,
            crosshair: [...crosshair] as [number, number, number],
            sixteenBit,
            nearest: true,
            size: [131, 97] as [number, number],
          };
          const r = await slice(page, { ...spec, raw: true, thick: { mm: 12, mode } });
          const w = worst(r, sixteenBit ? code16 : code8);
          expect(w.compared, 'most pixels are compared').toBeGreaterThan(0.3 * r.width * r.height);
          expect(w.max, `${plane} ${mode} ${sixteenBit ? 16 : 8}-bit`).toBeLessThanOrEqual(mode === 'average' ? 1 : 0);
          // A slab is not the plane: its MIP differs from the one-voxel slice somewhere.
          if (mode === 'mip') {
            const flat = await slice(page, { ...spec, raw: true });
            expect(
              r.gpu.some((v, i) => v !== flat.gpu[i]),
              `${plane} MIP differs from the plane`,
            ).toBe(true);
          }
        }
      }
      const grey = await slice(page, {
        ...base,
        plane,
        sixteenBit: true,
        nearest: false,
        window: [0.2, 0.7],
        size: [120, 90],
        thick: { mm: 8, mode: 'mip' },
      });
      expect(worst(grey, code8).max, `${plane} trilinear MIP, windowed`).toBeLessThanOrEqual(1);
    }
  });
});

test.describe('slice orientation', () => {
  test.beforeEach(async ({ page }) => openLab(page));

  test('markers on the patient’s right, anterior and superior sides land where the letters say, whatever the storage order', async ({
    page,
  }) => {
    // Stored LSA (x to the left, y superior, z anterior), anisotropic: no axis of storage matches a screen axis as stored.
    const storages: Array<Pick<SliceSpec, 'axes' | 'dims' | 'spacing'>> = [
      {
        axes: [
          [-1, 0, 0],
          [0, 0, 1],
          [0, 1, 0],
        ],
        dims: [40, 30, 24],
        spacing: [0.8, 1.5, 2],
      },
      {
        axes: [
          [1, 0, 0],
          [0, 1, 0],
          [0, 0, 1],
        ],
        dims: [36, 40, 20],
        spacing: [1, 0.9, 2.5],
      },
    ];
    for (const storage of storages) {
      const side = (plane: 'axial' | 'coronal' | 'sagittal') =>
        slice(page, { pattern: 'orientation', plane, ...storage, size: [160, 120], nearest: true, origin: [12, -40, 7] });
      const axial = await side('axial');
      expect(axial.letters).toEqual({ left: 'R', right: 'L', top: 'A', bottom: 'P' });
      expect(axial.markers['right']!.count).toBeGreaterThan(20);
      expect(axial.markers['right']!.x).toBeLessThan(axial.centre!.x - 10);
      expect(axial.markers['anterior']!.y).toBeLessThan(axial.centre!.y - 10);
      expect(axial.markers['superior']!.count).toBe(0);
      const coronal = await side('coronal');
      expect(coronal.letters).toEqual({ left: 'R', right: 'L', top: 'S', bottom: 'I' });
      expect(coronal.markers['right']!.x).toBeLessThan(coronal.centre!.x - 10);
      expect(coronal.markers['superior']!.y).toBeLessThan(coronal.centre!.y - 10);
      const sagittal = await side('sagittal');
      expect(sagittal.letters).toEqual({ left: 'A', right: 'P', top: 'S', bottom: 'I' });
      expect(sagittal.markers['anterior']!.x).toBeLessThan(sagittal.centre!.x - 10);
      expect(sagittal.markers['superior']!.y).toBeLessThan(sagittal.centre!.y - 10);
      expect(sagittal.markers['right']!.count).toBe(0);
    }
  });

  test('pixels are square in millimetres: a ball of the anisotropic phantom is as wide as it is tall', async ({ page }) => {
    const r = await slice(page, {
      pattern: 'orientation',
      plane: 'coronal',
      axes: [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
      ],
      dims: [40, 40, 16],
      spacing: [1, 1, 2.5],
      size: [200, 200],
      nearest: true,
    });
    // The faint ball (code 40, plus the markers inside it) spans the same pixels both ways.
    let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
    for (let i = 0; i < r.width * r.height; i++) {
      if (r.gpu[4 * i]! < 20) continue;
      const x = i % r.width;
      const y = Math.floor(i / r.width);
      [x0, x1, y0, y1] = [Math.min(x0, x), Math.max(x1, x), Math.min(y0, y), Math.max(y1, y)];
    }
    expect(Math.abs(x1 - x0 - (y1 - y0))).toBeLessThanOrEqual(6);
  });
});

test.describe('oblique planes', () => {
  test.beforeEach(async ({ page }) => openLab(page));

  const deg = Math.PI / 180;
  /** A turn of the planes about a patient axis, as the view state writes it (x, y, z, w). */
  const about = (axis: [number, number, number], degrees: number): [number, number, number, number] => {
    const s = Math.sin((degrees * deg) / 2);
    return [axis[0] * s, axis[1] * s, axis[2] * s, Math.cos((degrees * deg) / 2)];
  };
  const plus = (a: readonly number[], b: readonly number[], s: number) => a.map((v, k) => v + b[k]! * s) as [number, number, number];
  // Anisotropic, stored LPS-like (x to the patient's left) so no storage axis is a screen axis as stored.
  const storage = {
    dims: [64, 60, 40],
    spacing: [0.9, 1, 1.25],
    axes: [
      [-1, 0, 0],
      [0, 1, 0],
      [0, 0, 1],
    ],
    size: [180, 150],
    nearest: true,
  } satisfies Partial<SliceSpec>;

  test('a plane turned about the crosshair puts each marker in it where the rotation says, and the standard plane misses them', async ({
    page,
  }) => {
    // Two turns worked by hand: the coronal plane turned 35° about S (its right (−cos, −sin, 0), up S), and
    // the axial plane tilted 28° about R–L (its right the patient's left, up (0, cos, sin)).
    const cases = [
      { plane: 'coronal', rotation: about([0, 0, 1], 35), right: [-Math.cos(35 * deg), -Math.sin(35 * deg), 0], up: [0, 0, 1] },
      { plane: 'axial', rotation: about([1, 0, 0], 28), right: [-1, 0, 0], up: [0, Math.cos(28 * deg), Math.sin(28 * deg)] },
    ] as const;
    for (const c of cases) {
      // Markers at these in-plane offsets (mm along the turned plane's right and up) from the crosshair at the centre.
      const inPlane = [
        [12, 0],
        [0, 9],
        [-8, -7],
      ];
      const markers = inPlane.map(([a, b]) => plus(plus([0, 0, 0], c.right, a!), c.up, b!));
      const turned = await slice(page, { ...storage, pattern: 'markers', markers, plane: c.plane, rotation: [...c.rotation] });
      const mm = turned.mmPerPixel!;
      for (const [k, [a, b]] of inPlane.entries()) {
        const seen = turned.markers[String(k)]!;
        expect(seen.count, `${c.plane} marker ${k} is drawn`).toBeGreaterThan(20);
        // On the screen: a mm right of the crosshair and b mm above it, within a voxel.
        expect(Math.abs(seen.x - (turned.centre!.x + a! / mm)) * mm, `${c.plane} marker ${k} across`).toBeLessThan(0.9);
        expect(Math.abs(seen.y - (turned.centre!.y - b! / mm)) * mm, `${c.plane} marker ${k} up`).toBeLessThan(0.9);
      }
      // The standard plane does not pass through the markers off its axes.
      const standard = await slice(page, { ...storage, pattern: 'markers', markers, plane: c.plane });
      expect(standard.markers[c.plane === 'coronal' ? '0' : '1']!.count).toBe(0);
    }
  });

  test('a double-oblique plane samples the stored code exactly (nearest) and within one code (trilinear), and says its letters', async ({
    page,
  }) => {
    // 25° about S, then 40° about the turned coronal normal (R·(0, 1, 0)): a double-oblique set.
    const first = about([0, 0, 1], 25);
    const n = [-Math.sin(25 * deg), Math.cos(25 * deg), 0] as [number, number, number];
    const second = about(n, 40);
    // q = second · first (Hamilton product), x y z w.
    const [x1, y1, z1, w1] = second;
    const [x2, y2, z2, w2] = first;
    const rotation: [number, number, number, number] = [
      w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
      w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
      w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
      w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
    ];
    for (const plane of ['axial', 'coronal', 'sagittal'] as const) {
      for (const sixteenBit of [false, true]) {
        const r = await slice(page, { ...base, plane, sixteenBit, nearest: true, raw: true, size: [131, 97], rotation });
        const w = worst(r, sixteenBit ? code16 : code8);
        expect(w.compared, 'most pixels are compared').toBeGreaterThan(0.3 * r.width * r.height);
        expect(w.max, `${plane} ${sixteenBit ? 16 : 8}-bit`).toBe(0);
      }
      const smooth = await slice(page, {
        ...base,
        pattern: 'smooth',
        plane,
        sixteenBit: true,
        nearest: false,
        raw: true,
        size: [120, 90],
        rotation,
      });
      expect(worst(smooth, code16).max, `${plane} trilinear`).toBeLessThanOrEqual(1);
    }
    const coronal = await slice(page, { ...base, plane: 'coronal', size: [60, 60], rotation });
    // The coronal plane turned 25° about S keeps R on the left; the 40° turn about its normal leaves its letters too.
    expect(coronal.letters).toEqual({ left: 'R', right: 'L', top: 'S', bottom: 'I' });
  });
});
