import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { deflateRawSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import type { MontageManifest } from '../../../../contracts/montage';
import { readSegmentationManifest } from '../../../../contracts/segmentation-schema';
import { convert, listSegments } from '../../../../scripts/make-montage/convert';
import { decodeLabels } from '../../../../scripts/lib/montage-codes';
import { scratch } from '../helpers';
import {
  encodeFrames,
  enhancedStudy,
  segBytes,
  slicePosition,
  sopUid,
  type SegFrame,
  type SegSpec,
  studySpec,
  writeStudy,
} from '../seg-fixtures';

const file = scratch();

const STUDY = studySpec();

let folders = 0;
/** The study's slices in a folder of their own (with `extra` files beside them). */
const studyFolder = (extra: Record<string, Uint8Array> = {}) => writeStudy(file(`study-${++folders}`), STUDY, extra);

/** A frame's pixels with 1 (or `value`) at the given (column, row) pixels. */
function mask(cells: Array<[number, number]>, value = 1): number[] {
  const pixels = new Array<number>(STUDY.columns * STUDY.rows).fill(0);
  for (const [c, r] of cells) pixels[r * STUDY.columns + c] = value;
  return pixels;
}

/** Where pixel (c, r) of slice z lies, in RAS mm (the study is axial, LPS: x and y turn over). */
function rasOf(c: number, r: number, z: number): [number, number, number] {
  const p = slicePosition(STUDY, z);
  return [-(p[0]! + STUDY.spacing[1] * c), -(p[1]! + STUDY.spacing[0] * r), p[2]!];
}

/** The montage voxel index at a RAS point, through the manifest's orientation. */
function voxelAt(m: Pick<MontageManifest, 'dims' | 'spacing' | 'orientation'>, ras: number[]): number {
  const index = [0, 1, 2].map((a) => {
    const axis = m.orientation.axes[a]!;
    const along = [0, 1, 2].reduce((sum, k) => sum + axis[k]! * (ras[k]! - m.orientation.origin[k]!), 0);
    return Math.round(along / m.spacing[a]!);
  });
  return index[0]! + m.dims[0] * (index[1]! + m.dims[1] * index[2]!);
}

/** Two segments: a 2×2 block on slices 1 and 2, a single pixel on slice 3 (0.6 × 0.8 × 2 mm voxels). */
const LIVER: Array<[number, number, number]> = [1, 2].flatMap((z) =>
  [
    [1, 0],
    [2, 0],
    [1, 1],
    [2, 1],
  ].map(([c, r]) => [c!, r!, z] as [number, number, number]),
);
const LESION: [number, number, number] = [4, 3, 3];

function frames(): SegFrame[] {
  const liver = (z: number) => mask(LIVER.filter((p) => p[2] === z).map(([c, r]) => [c, r]));
  // Out of order, the segments interleaved; 30 pixels a frame, so frames do not start on byte boundaries.
  return [
    { segment: 1, slice: 2, pixels: liver(2) },
    { segment: 2, slice: 3, pixels: mask([[LESION[0], LESION[1]]]) },
    { segment: 1, slice: 1, pixels: liver(1) },
  ];
}

/** CIELab in DICOM's scaling (PS3.3 C.10.7.1.1): L 0..100 and a, b -128..127 onto 0..65535. */
const dicomLab = (l: number, a: number, b: number): [number, number, number] => [
  Math.round((l * 65535) / 100),
  Math.round(((a + 128) * 65535) / 255),
  Math.round(((b + 128) * 65535) / 255),
];

const SEGMENTS: SegSpec['segments'] = [
  // sRGB red is CIELab (53.24, 80.09, 67.20) under D65.
  { number: 1, label: 'Liver', property: 'Liver', lab: dicomLab(53.24, 80.09, 67.2) },
  { number: 2, property: 'Neoplasm' },
];

const seg = (over: Partial<SegSpec> = {}) =>
  file(`seg-${++folders}.dcm`, segBytes({ study: STUDY, type: 'BINARY', segments: SEGMENTS, frames: frames(), ...over }));

/** Brute force over the pixels a segment covers: count, mL, centroid, mean of the study's values (100 z + 10 r + c). */
function expected(cells: Array<[number, number, number]>) {
  const n = cells.length;
  const centroid = [0, 1, 2].map((a) => cells.reduce((s, [c, r, z]) => s + rasOf(c, r, z)[a]!, 0) / n);
  const mean = cells.reduce((s, [c, r, z]) => s + 100 * z + 10 * r + c, 0) / n;
  return { voxels: n, volumeMl: (n * 0.6 * 0.8 * 2) / 1000, centroid, mean };
}

async function converted(segFile: string, study = studyFolder()) {
  const out = file(`out-${++folders}`);
  const result = await convert(study, out, { bits: 16 }, [{ labels: segFile }]);
  const { codes } = decodeLabels(join(out, 'labels/1'));
  return { montage: result.manifest, segmentations: result.segmentations, codes, out };
}

describe('DICOM SEG onto its study', () => {
  it('places binary frames (bit-packed across frames, out of order) by their plane positions, with names, colours and measures', async () => {
    const { montage, segmentations, codes } = await converted(seg());
    const labels = readSegmentationManifest(segmentations[0], montage.dims);
    expect(labels.source).toBe('dicom-seg');
    expect(labels.segments.map((s) => [s.value, s.name, s.property])).toEqual([
      [1, 'Liver', 'Liver'],
      [2, 'Neoplasm', 'Neoplasm'],
    ]);
    const [red, g, b] = labels.segments[0]!.colour;
    expect(red).toBeGreaterThanOrEqual(253);
    expect(g + b).toBeLessThanOrEqual(4);
    // At each segmented pixel's RAS point, the label pages hold its segment's code; everywhere else 0.
    const want = new Map<number, number>();
    for (const [c, r, z] of LIVER) want.set(voxelAt(montage, rasOf(c, r, z)), 1);
    want.set(voxelAt(montage, rasOf(...LESION)), 2);
    expect(want.size).toBe(LIVER.length + 1);
    for (let n = 0; n < codes.length; n++) expect(codes[n], `voxel ${n}`).toBe(want.get(n) ?? 0);
    for (const [segment, cells] of [
      [labels.segments[0]!, LIVER],
      [labels.segments[1]!, [LESION]],
    ] as const) {
      const e = expected([...cells]);
      expect(segment.voxels).toBe(e.voxels);
      expect(segment.volumeMl).toBeCloseTo(e.volumeMl, 9);
      segment.centroidRas!.forEach((v, a) => expect(v).toBeCloseTo(e.centroid[a]!, 6));
      expect(segment.mean).toBeCloseTo(e.mean, 6);
    }
  });

  it('keeps no patient name, identifier, date or UID of the SEG or the study', async () => {
    const { out } = await converted(seg());
    const text = readFileSync(join(out, 'labels/1/manifest.json'), 'utf8') + readFileSync(join(out, 'manifest.json'), 'utf8');
    for (const secret of ['DOE', 'PID-SEG-4711', '20240229', STUDY.frameOfReference, STUDY.seriesUid, '1.2.826.0.1.99'])
      expect(text).not.toContain(secret);
  });

  it('places frames that state no plane position by the source images they name', async () => {
    const placed = frames().map((f) => ({ ...f, shift: null }));
    const bySource = await converted(seg({ frames: placed }));
    const byPlane = await converted(seg());
    expect([...bySource.codes]).toEqual([...byPlane.codes]);
    expect(bySource.codes.some((c) => c !== 0)).toBe(true);
  });

  it('reads binary frames compressed with RLE or Deflated Image Frame Compression as the uncompressed ones, and refuses the other codecs by name', async () => {
    // RLE: one segment of literal runs (up to 128 bytes each), after the 64-byte header.
    const rle = (packed: Uint8Array) => {
      const runs: number[] = [];
      for (let at = 0; at < packed.length; at += 128) runs.push(Math.min(128, packed.length - at) - 1, ...packed.subarray(at, at + 128));
      const header = new Uint8Array(64);
      new DataView(header.buffer).setUint32(0, 1, true);
      new DataView(header.buffer).setUint32(4, 64, true);
      return Uint8Array.from([...header, ...runs]);
    };
    const plain = await converted(seg());
    for (const encapsulated of [
      { syntax: '1.2.840.10008.1.2.5', encode: rle },
      { syntax: '1.2.840.10008.1.2.8.1', encode: (packed: Uint8Array) => new Uint8Array(deflateRawSync(packed)) },
    ]) {
      const compressed = await converted(seg({ encapsulated }));
      expect([...compressed.codes], encapsulated.syntax).toEqual([...plain.codes]);
    }
    expect(plain.codes.some((c) => c !== 0)).toBe(true);
  });

  it('reads binary frames in JPEG 2000 and JPEG-LS (a sample a pixel) as the uncompressed ones, and refuses lossy JPEG', async () => {
    const plain = await converted(seg());
    for (const [syntax, codec] of [
      ['1.2.840.10008.1.2.4.90', 'j2k'],
      ['1.2.840.10008.1.2.4.80', 'jpeg-ls'],
    ] as const) {
      const pixels = frames().map((f) => Uint8Array.from(f.pixels));
      const encoded = encodeFrames(codec, pixels, STUDY.columns, STUDY.rows);
      let k = 0;
      const compressed = await converted(seg({ encapsulated: { syntax, encode: () => encoded[k++]!, unpacked: true } }));
      expect([...compressed.codes], syntax).toEqual([...plain.codes]);
    }
    await expect(converted(seg({ encapsulated: { syntax: '1.2.840.10008.1.2.4.50', encode: (f) => f, unpacked: true } }))).rejects.toThrow(
      /binary frames are compressed with JPEG baseline \(process 1\), which loses pixels; a mask is read lossless only/,
    );
  });

  it('places frames on an enhanced multi-frame study by the frame of it they name', async () => {
    const study = file(`enhanced-${++folders}.dcm`, enhancedStudy(STUDY));
    const placed = frames().map((f) => ({ ...f, shift: null, source: `${STUDY.seriesUid}.1`, sourceFrame: f.slice + 1 }));
    const onEnhanced = await converted(seg({ frames: placed }), study);
    const onSeries = await converted(seg());
    expect(onEnhanced.montage.dims).toEqual(onSeries.montage.dims);
    expect([...onEnhanced.codes]).toEqual([...onSeries.codes]);
    expect(onEnhanced.segmentations[0]!.segments.map((s) => s.mean)).toEqual(onSeries.segmentations[0]!.segments.map((s) => s.mean));
    // A frame number the study lacks is a missing source image.
    const missing = placed.map((f, k) => (k === 0 ? { ...f, sourceFrame: 99 } : f));
    await expect(converted(seg({ frames: missing }), study)).rejects.toThrow(/frame 1 names a source image that is not in the study/);
  });

  it('says when the SEG states no frame of reference, and places it by its positions', async () => {
    const { segmentations } = await converted(seg({ frameOfReference: '' }));
    expect(segmentations[0]!.notes.join('\n')).toMatch(
      /the SEG states no frame of reference: the SEG is placed by its frames' positions alone/,
    );
    expect(segmentations[0]!.segments.map((s) => s.voxels)).toEqual([8, 1]);
  });

  it('thresholds a fractional SEG at half its maximum, and says so', async () => {
    // 128 of 255 is in, 127 is out.
    const fractional = seg({
      type: 'FRACTIONAL',
      segments: [SEGMENTS[0]!],
      frames: [{ segment: 1, slice: 0, pixels: mask([[0, 0]], 128).map((v, p) => (p === 1 ? 127 : p === 2 ? 255 : v)) }],
    });
    const { segmentations, codes } = await converted(fractional);
    expect(segmentations[0]!.segments[0]!.voxels).toBe(2);
    expect(codes.filter((c) => c !== 0)).toHaveLength(2);
    expect(segmentations[0]!.notes.join('\n')).toMatch(/fractional SEG \(probability\).*at least half its maximum value \(255\)/);
  });

  it('reads a label-map SEG (segment numbers in the pixels)', async () => {
    const labelmap = seg({
      type: 'LABELMAP',
      frames: [{ slice: 3, pixels: mask([[0, 0]], 1).map((v, p) => (p === 7 ? 2 : v)) }],
    });
    const { segmentations } = await converted(labelmap);
    expect(segmentations[0]!.segments.map((s) => [s.value, s.voxels])).toEqual([
      [1, 1],
      [2, 1],
    ]);
  });

  it('keeps the lowest segment where two overlap, with a note', async () => {
    const both = seg({
      frames: [
        { segment: 2, slice: 0, pixels: mask([[3, 3]]) },
        { segment: 1, slice: 0, pixels: mask([[3, 3]]) },
      ],
    });
    const { segmentations } = await converted(both);
    expect(segmentations[0]!.segments.map((s) => [s.value, s.voxels])).toEqual([[1, 1]]);
    expect(segmentations[0]!.notes.join('\n')).toMatch(/1 voxel\(s\) lie in more than one segment/);
  });

  it('is left out of a series folder that holds it beside the slices', async () => {
    const bytes = segBytes({ study: STUDY, type: 'BINARY', segments: SEGMENTS, frames: frames() });
    const { montage } = await converted(seg(), studyFolder({ 'seg.dcm': bytes }));
    expect(montage.dims).toEqual([6, 5, 4]);
  });

  it('lists its segments on the study given with --grid, and asks for the study without one', async () => {
    const segFile = seg();
    const { segments } = await listSegments({ labels: segFile }, studyFolder());
    expect(segments.map((s) => [s.value, s.name, s.voxels])).toEqual([
      [1, 'Liver', 8],
      [2, 'Neoplasm', 1],
    ]);
    await expect(listSegments({ labels: segFile })).rejects.toThrow(
      /placed on the study it was made on: give that study too \(--grid STUDY\)/,
    );
  });

  const refusals: Array<[string, () => string, RegExp]> = [
    ['another frame of reference', () => seg({ frameOfReference: '1.2.826.0.1.99.77' }), /frame of reference is not the study's/],
    [
      'a frame off the study planes (half a pixel sideways)',
      () => seg({ frames: [{ ...frames()[0]!, shift: [0.3, 0, 0] }] }),
      /frame 1 does not lie on the study's planes/,
    ],
    ['a frame beyond the last slice', () => seg({ frames: [{ ...frames()[0]!, shift: [0, 0, 8] }] }), /frame 1 lies outside the study/],
    [
      'a frame that names a missing source image',
      () => seg({ frames: [{ ...frames()[0]!, shift: null, source: `${sopUid(STUDY, 0)}.999` }] }),
      /frame 1 names a source image that is not in the study/,
    ],
    [
      'a frame that names a segment it does not describe',
      () => seg({ frames: [{ ...frames()[0]!, segment: 9 }] }),
      /frame 1 names segment 9, which the SEG does not describe/,
    ],
    ['more frames stated than described', () => seg({ numberOfFrames: 4 }), /has 4 frames, but its per-frame groups describe 3/],
  ];
  for (const [what, make, message] of refusals) {
    it(`refuses ${what}, with the reason`, async () => {
      await expect(converted(make())).rejects.toThrow(message);
    });
  }

  it('refuses a SEG given as the study', async () => {
    await expect(convert(seg(), file(`out-${++folders}`), {})).rejects.toThrow(/is a DICOM SEG \(a segmentation\), not a study/);
  });
});
