import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import type { MontageManifest } from '../../../../contracts/montage';
import { convert, listSegments } from '../../../../scripts/make-montage/convert';
import { decodeLabels } from '../../../../scripts/lib/montage-codes';
import { scratch } from '../helpers';
import { rtStructBytes, writeStudy, type RtRoi, studySpec } from '../seg-fixtures';

const file = scratch();

/** 8 columns × 6 rows × 3 slices, 1 mm pixels 2 mm apart, axial LPS: pixel (c, r) of slice z is at (10 + c, 20 + r, 30 + 2 z). */
const STUDY = studySpec({ columns: 8, rows: 6, slices: 3, spacing: [1, 1] });

let folders = 0;
const studyFolder = () => writeStudy(file(`study-${++folders}`), STUDY);

/** A rectangle's outline around the pixel centres of columns c0..c1 and rows r0..r1 of slice z (LPS mm). */
function box(c0: number, c1: number, r0: number, r1: number, z: number): Array<[number, number, number]> {
  const [x0, x1, y0, y1] = [10 + c0 - 0.5, 10 + c1 + 0.5, 20 + r0 - 0.5, 20 + r1 + 0.5];
  return [
    [x0, y0, 30 + 2 * z],
    [x1, y0, 30 + 2 * z],
    [x1, y1, 30 + 2 * z],
    [x0, y1, 30 + 2 * z],
  ];
}

function voxelAt(m: Pick<MontageManifest, 'dims' | 'spacing' | 'orientation'>, ras: number[]): number {
  const index = [0, 1, 2].map((a) => {
    const axis = m.orientation.axes[a]!;
    return Math.round([0, 1, 2].reduce((sum, k) => sum + axis[k]! * (ras[k]! - m.orientation.origin[k]!), 0) / m.spacing[a]!);
  });
  return index[0]! + m.dims[0] * (index[1]! + m.dims[1] * index[2]!);
}

// The body: columns 1..6, rows 1..4 on every slice, with a hole (columns 3..4, rows 2..3) on slice 1;
// a lesion inside it on slice 2 (columns 2..3, rows 2..3); a marker that is only a point.
const ROIS: RtRoi[] = [
  {
    number: 1,
    name: 'BODY',
    colour: [0, 255, 0],
    type: 'EXTERNAL',
    contours: [box(1, 6, 1, 4, 0), box(1, 6, 1, 4, 1), box(3, 4, 2, 3, 1), box(1, 6, 1, 4, 2)],
  },
  { number: 7, name: 'GTV', colour: [255, 0, 0], type: 'GTV', contours: [box(2, 3, 2, 3, 2)] },
  { number: 3, name: 'Marker', points: [[12, 22, 30]], contours: [] },
];
const inBody = (c: number, r: number, z: number) =>
  c >= 1 && c <= 6 && r >= 1 && r <= 4 && !(z === 1 && c >= 3 && c <= 4 && r >= 2 && r <= 3);
const inLesion = (c: number, r: number, z: number) => z === 2 && c >= 2 && c <= 3 && r >= 2 && r <= 3;

describe('RT structure sets onto their study', () => {
  it('fills each structure from its contours (holes by the even-odd rule), the smaller showing where they overlap', async () => {
    const rt = file('rtstruct.dcm', rtStructBytes(STUDY, ROIS));
    const out = file(`out-${++folders}`);
    const { manifest, segmentations } = await convert(studyFolder(), out, { bits: 16 }, [{ labels: rt }]);
    const { manifest: labels, codes } = decodeLabels(join(out, 'labels/1'));
    expect(labels.segments.map((s) => [s.value, s.name, s.colour, s.property, s.voxels])).toEqual([
      [1, 'BODY', [0, 255, 0], 'EXTERNAL', 6 * 4 * 3 - 4 - 4],
      [7, 'GTV', [255, 0, 0], 'GTV', 4],
    ]);
    const want = new Map<number, number>();
    for (let z = 0; z < 3; z++)
      for (let r = 0; r < 6; r++)
        for (let c = 0; c < 8; c++) {
          const code = inLesion(c, r, z) ? 2 : inBody(c, r, z) ? 1 : 0;
          if (code) want.set(voxelAt(manifest, [-(10 + c), -(20 + r), 30 + 2 * z]), code);
        }
    for (let n = 0; n < codes.length; n++) expect(codes[n], `voxel ${n}`).toBe(want.get(n) ?? 0);
    expect(segmentations[0]!.notes).toEqual(
      expect.arrayContaining([
        'an RT structure set of 3 structure(s), filled from their contours',
        '4 voxel(s) lie in more than one structure: each shows the smallest one there',
        '1 contour(s) that are no closed plane (points, open lines) were left out',
      ]),
    );
    const text = readFileSync(join(out, 'labels/1/manifest.json'), 'utf8');
    for (const secret of ['DOE', 'PID-SEG-4711', '20240229', STUDY.frameOfReference, '1.2.826.0.1.99']) expect(text).not.toContain(secret);
  });

  it('refuses a structure set drawn on another scan, and one given without its study', async () => {
    const other = file('other.dcm', rtStructBytes(STUDY, ROIS, '1.2.826.0.1.99.77'));
    await expect(listSegments({ labels: other }, studyFolder())).rejects.toThrow(/frame of reference is not the study's/);
    await expect(listSegments({ labels: file('alone.dcm', rtStructBytes(STUDY, ROIS)) })).rejects.toThrow(
      /is placed on the study it was drawn on: give that study too/,
    );
  });

  it('leaves out contours off the study planes or outside it, with notes', async () => {
    const shifted = box(1, 2, 1, 2, 0).map(([x, y, z]) => [x, y, z + 0.9] as [number, number, number]);
    const beyond = box(1, 2, 1, 2, 5);
    const rt = file('odd.dcm', rtStructBytes(STUDY, [{ number: 2, name: 'Odd', contours: [shifted, beyond, box(1, 2, 1, 2, 0)] }]));
    const { segments, notes } = await listSegments({ labels: rt }, studyFolder());
    expect(segments.map((s) => [s.name, s.voxels])).toEqual([['Odd', 4]]);
    expect(notes).toContain("1 contour(s) lie in none of the study's planes and were left out");
    expect(notes).toContain('1 contour(s) lie outside the study and were left out');
  });
});
