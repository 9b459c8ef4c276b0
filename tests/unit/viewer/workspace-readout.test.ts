import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../../contracts/montage';
import { planeAxes, STANDARD_PLANES, turnPlanes, voxelToPatient, type PatientGeometry } from '../../../site/src/raycaster/slice-geometry';
import { arrayReader } from '../../../site/src/raycaster/volume-data';
import { deviceRect } from '../../../site/src/viewer/workspace-layout';
import {
  montageReadout,
  planeReadout,
  sliceHelp,
  sliceKeyAction,
  thickReadout,
  valueReadout,
  wheelStep,
  ZOOM_LIMITS,
  zoomSliceView,
  type ReadoutVolume,
} from '../../../site/src/viewer/workspace-readout';

const geometry: PatientGeometry = {
  dims: [4, 3, 2],
  spacing: [1, 2, 3],
  axes: [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ],
  origin: [-10, 5, 20],
};
const codes = (n: number) => Uint16Array.from({ length: n }, (_, i) => i * 1000);

describe('workspace readouts', () => {
  it('reads the stored value at the nearest voxel in physical units, with the 16-bit code', () => {
    const ct: ReadoutVolume = {
      ...geometry,
      sixteenBit: true,
      domain: { min: -1024, max: 64511 },
      reader: arrayReader(codes(24), geometry.dims),
    };
    const p = voxelToPatient(ct, [1, 2, 1]);
    // index 1 + 4 * (2 + 3 * 1) = 21: code 21000, value -1024 + 21000
    expect(valueReadout(ct, p, 'HU')).toBe('19976 HU (stored 21000) at voxel 1, 2, 1');
    expect(valueReadout(ct, [p[0] + 0.4, p[1] - 0.9, p[2] + 1.4], 'HU')).toBe('19976 HU (stored 21000) at voxel 1, 2, 1');
  });

  it('shows fractions with precision that follows the size, no unit when there is none, and nothing outside', () => {
    const mr: ReadoutVolume = {
      ...geometry,
      sixteenBit: false,
      domain: { min: 0, max: 1 },
      reader: arrayReader(
        Uint8Array.from({ length: 24 }, (_, i) => i * 10),
        geometry.dims,
      ),
    };
    expect(valueReadout(mr, voxelToPatient(mr, [1, 0, 0]), '')).toBe('0.039 at voxel 1, 0, 0');
    const big: ReadoutVolume = { ...mr, domain: { min: 0, max: 2550.5 } };
    expect(valueReadout(big, voxelToPatient(big, [1, 0, 0]), 'a.u.')).toBe('100.0 a.u. at voxel 1, 0, 0');
    expect(valueReadout(mr, [-100, 0, 0], '')).toBe('');
  });

  it("says each plane's position along its normal with the patient letter, and its slice index", () => {
    const centre: Vec3 = voxelToPatient(geometry, [2, 1, 1]);
    expect(planeReadout(geometry, 'axial', centre)).toEqual({ text: 'S 23.0 mm · slice 1 of 0–1', mm: 23, index: 1 });
    expect(planeReadout(geometry, 'sagittal', centre).text).toBe('L 8.0 mm · slice 2 of 0–3');
    const below: Vec3 = [centre[0], centre[1], -4];
    expect(planeReadout(geometry, 'axial', below).text).toMatch(/^I 4\.0 mm/);
    expect(montageReadout(7, 20)).toBe('Slice 7 of 0–19');
    // A turned plane: the distance along its own normal, the letter of the patient axis nearest it, and that it is oblique.
    const turned = turnPlanes(STANDARD_PLANES, [0, 0, 1], Math.PI / 4 + 0.1);
    const oblique = planeReadout(geometry, 'sagittal', centre, turned);
    const n = planeAxes('sagittal', turned).normal;
    expect(oblique.mm).toBeCloseTo(centre[0] * n[0] + centre[1] * n[1] + centre[2] * n[2], 12);
    expect(oblique.text).toMatch(/^[AP] \d+\.\d mm · slice \d+ of 0–\d+ · oblique$/);
    expect(planeReadout(geometry, 'sagittal', centre, STANDARD_PLANES).text).toBe('L 8.0 mm · slice 2 of 0–3');
  });

  it('steps by the key table and the wheel, zooms within the limits, and Home fits', () => {
    expect([sliceKeyAction('ArrowUp'), sliceKeyAction('ArrowLeft'), sliceKeyAction('PageDown')]).toEqual([
      { step: 1 },
      { step: -1 },
      { step: -10 },
    ]);
    expect(sliceKeyAction('+')).toEqual({ zoom: 1.25 });
    expect(sliceKeyAction('=')).toEqual({ zoom: 1.25 });
    expect(sliceKeyAction('-')).toEqual({ zoom: 0.8 });
    expect(sliceKeyAction('Home')).toEqual({ reset: { zoom: 1, pan: [0, 0] } });
    expect(sliceKeyAction('x')).toBeNull();
    expect([wheelStep(-3, false), wheelStep(5, false), wheelStep(-1, true)]).toEqual([1, -1, 10]);
    const view = { zoom: 1, pan: [3, -2] as [number, number] };
    expect(zoomSliceView(view, 2)).toEqual({ zoom: 2, pan: [3, -2] });
    expect(zoomSliceView(view, 1000).zoom).toBe(ZOOM_LIMITS.max);
    expect(zoomSliceView(view, 0.001).zoom).toBe(ZOOM_LIMITS.min);
  });

  it('describes each slice view and the montage for assistive technology', () => {
    expect(sliceHelp('coronal')).toMatch(/^Coronal slice: click or drag/);
    expect(sliceHelp('slices')).toMatch(/^All slices: every stored slice tiled/);
  });
});

describe('a thick slice’s readout', () => {
  it('names the mode and the thickness its whole slices cover, and says marks stay on the central plane', () => {
    expect(thickReadout(geometry, 'axial', { mm: 9, mode: 'mip' })).toBe(
      'MIP 9.0 mm (3 slices); marks and statistics on the central plane',
    );
    expect(thickReadout(geometry, 'coronal', { mm: 9, mode: 'minip' })).toBe(
      'MinIP 10.0 mm (5 slices); marks and statistics on the central plane',
    );
    expect(thickReadout(geometry, 'sagittal', { mm: 4, mode: 'average' })).toBe(
      'Mean 5.0 mm (5 slices); marks and statistics on the central plane',
    );
  });

  it('says nothing for the one-voxel plane or a thickness under two slices', () => {
    expect(thickReadout(geometry, 'axial', undefined)).toBe('');
    expect(thickReadout(geometry, 'axial', { mm: 0, mode: 'mip' })).toBe('');
    expect(thickReadout(geometry, 'axial', { mm: 5.9, mode: 'mip' })).toBe('');
  });
});

describe('view rectangles in the drawing buffer', () => {
  it('flips to a bottom-left origin and scales by the device pixel ratio, neighbours sharing their edge', () => {
    expect(deviceRect({ view: 'axial', x: 0, y: 0, width: 100, height: 50 }, 1, 200)).toEqual({ x: 0, y: 150, width: 100, height: 50 });
    const left = deviceRect({ view: 'axial', x: 0, y: 0, width: 33.4, height: 20 }, 1.5, 60);
    const right = deviceRect({ view: 'coronal', x: 33.4, y: 0, width: 33.4, height: 20 }, 1.5, 60);
    expect(left.x + left.width).toBe(right.x);
    expect(deviceRect({ view: '3d', x: 5, y: 5, width: 0.1, height: 0.1 }, 1, 10)).toMatchObject({ width: 1, height: 1 });
  });
});
