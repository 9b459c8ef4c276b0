import { thickSamples } from '../../../site/src/raycaster/thick-slice';
import { describe, expect, it } from 'vitest';
import {
  montageGrid,
  montagePick,
  montagePoint,
  normalised,
  planSlice,
  scaleGrid,
  sliceBounds,
} from '../../../site/src/raycaster/slice-plan';
import { FITTED, sliceFrame, volumeCentre, voxelToPatient, type PatientGeometry } from '../../../site/src/raycaster/slice-geometry';

const ras: PatientGeometry = {
  dims: [40, 30, 25],
  spacing: [1, 2, 1.5],
  axes: [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ],
  origin: [0, 0, 0],
};

describe('the all-slices montage', () => {
  it('shows every slice as large as the view allows, tiles at the slice’s millimetre aspect', () => {
    const grid = montageGrid(ras, 800, 600);
    expect(grid.columns * grid.rows).toBeGreaterThanOrEqual(25);
    expect((grid.columns - 1) * grid.rows).toBeLessThan(25);
    expect(grid.tile.width / grid.tile.height).toBeCloseTo(40 / 60, 1);
    expect(grid.columns * grid.tile.width).toBeLessThanOrEqual(800);
    expect(grid.rows * grid.tile.height).toBeLessThanOrEqual(600);
    // Voxel x runs to the patient's right here: mirrored, so the right is on the screen's left.
    expect(grid.flip).toEqual([true, false]);
  });

  it('keeps its picks when measured in other pixels (device to CSS)', () => {
    const device = montageGrid(ras, 1000, 700);
    const css = scaleGrid(device, 0.5);
    const p = voxelToPatient(ras, [30, 5, 20]);
    const at = montagePoint(ras, device, p);
    const half = montagePoint(ras, css, p);
    expect(half.slice).toBe(at.slice);
    expect(half.x).toBeCloseTo(at.x / 2, 9);
    expect(montagePick(ras, css, half.x, half.y)!.slice).toBe(20);
  });

  it('finds the slice and point under a pixel, and the pixel of a point', () => {
    const grid = montageGrid(ras, 800, 600);
    const p = voxelToPatient(ras, [7, 21, 13]);
    const at = montagePoint(ras, grid, p);
    expect(at.slice).toBe(13);
    const picked = montagePick(ras, grid, at.x, at.y)!;
    expect(picked.slice).toBe(13);
    for (let a = 0; a < 3; a++) expect(picked.patient[a]).toBeCloseTo(p[a]!, 6);
    expect(montagePick(ras, grid, grid.offset.x - 1, grid.offset.y)).toBeNull();
  });
});

describe('the slice program’s uniforms', () => {
  const volume = { ...ras, sixteenBit: true, domain: { min: -1024, max: 65535 - 1024 } };
  it('converts the window to normalised sample values and names the view’s rectangle', () => {
    const frame = sliceFrame(ras, 'axial', volumeCentre(ras), FITTED, 100, 80);
    const plan = planSlice(volume, { frame, window: [-1024, 65535 - 1024], nearest: true }, { x: 10, y: 20, width: 100, height: 80 });
    expect(plan.uniforms['uWindow']!.value).toEqual([0, 1]);
    expect(plan.defines).toEqual({
      MONTAGE: false,
      SIXTEEN_BIT: true,
      NEAREST: true,
      RAW: false,
      THICK: 0,
      LABELS: false,
      LABEL16: false,
      LABEL_OUTLINE: false,
    });
    expect(plan.rect).toEqual({ x: 10, y: 20, width: 100, height: 80 });
    expect(normalised(volume.domain, 40)).toBeCloseTo(1064 / 65535, 12);
    // A thick slice: the mode's switch, the samples each side, and one step along the normal in texture space.
    const thick = planSlice(
      volume,
      { frame, window: [0, 1], nearest: true, thick: { mm: 20, mode: 'minip' } },
      { x: 0, y: 0, width: 100, height: 80 },
    );
    expect(thick.defines['THICK']).toBe(2);
    const { stepMm, half } = thickSamples(ras, frame, 20);
    expect(thick.uniforms['uThickHalf']!.value).toBe(half);
    expect(half).toBeGreaterThan(0);
    const step = thick.uniforms['uThickStep']!.value as number[];
    expect(Math.hypot(...step)).toBeCloseTo(stepMm / (ras.spacing[2]! * ras.dims[2]!), 9);
    // A segmentation over it: its switches, its opacity clamped to 0..1, filled or outlined.
    const labelled = planSlice(
      volume,
      { frame, window: [0, 1], nearest: false, labels: { opacity: 1.4, outline: true, sixteen: true } },
      { x: 0, y: 0, width: 100, height: 80 },
    );
    expect([labelled.defines['LABELS'], labelled.defines['LABEL16'], labelled.defines['LABEL_OUTLINE']]).toEqual([true, true, true]);
    expect(labelled.uniforms['uLabelOpacity']!.value).toBe(1);
    // Too thin for two more slices, or the montage: the one plane.
    expect(
      planSlice(volume, { frame, window: [0, 1], nearest: true, thick: { mm: 0.1, mode: 'mip' } }, { x: 0, y: 0, width: 100, height: 80 })
        .defines['THICK'],
    ).toBe(0);
  });

  it('shades only the part of the view the volume covers (with a pixel to spare)', () => {
    // The axial view fits x (40 mm) by y (60 mm) into 300×100: 1.67 mm a pixel, the volume 24 pixels wide of 300.
    const frame = sliceFrame(ras, 'axial', volumeCentre(ras), FITTED, 300, 100);
    const [x0, y0, x1, y1] = sliceBounds(ras, frame);
    expect(y0).toBe(-1);
    expect(y1).toBe(1);
    const width = ((x1 - x0) / 2) * 300;
    expect(width).toBeGreaterThanOrEqual(40 / 0.6 + 2);
    expect(width).toBeLessThanOrEqual(40 / 0.6 + 4);
    // Its edges on whole pixels.
    for (const edge of [x0, x1]) expect(((edge + 1) / 2) * 300).toBeCloseTo(Math.round(((edge + 1) / 2) * 300), 9);
    // Zoomed in far, it is the whole view.
    expect(sliceBounds(ras, sliceFrame(ras, 'axial', volumeCentre(ras), { zoom: 10, pan: [0, 0] }, 300, 100))).toEqual([-1, -1, 1, 1]);
  });

  it('draws the montage only over its grid, centred in the view', () => {
    const montage = montageGrid(ras, 300, 200);
    const plan = planSlice(volume, { montage, window: [0, 100], nearest: false }, { x: 0, y: 0, width: 300, height: 200 });
    expect(plan.rect.width).toBe(montage.columns * montage.tile.width);
    expect(plan.rect.x).toBe(montage.offset.x);
    expect(plan.uniforms['uMontage']!.value).toEqual([montage.columns, montage.rows, 25]);
  });
});
