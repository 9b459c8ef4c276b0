import { rmSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { convert, listSegments } from '../../../scripts/make-montage/convert';
import { InputError } from '../../../converter/errors';
import { bytesOf, dicomBytes, gz, mhaBytes, niftiBytes, nrrdBytes } from './fixtures';
import { scratch } from './helpers';
import { rtStructBytes, segBytes, studySpec, writeStudy } from './seg-fixtures';

const file = scratch();
const CASES_PER_FORMAT = Number(process.env['FUZZ_CASES'] ?? 250);
const SEED = Number(process.env['FUZZ_SEED'] ?? 0x7e55e7a);

/** mulberry32: a small seeded generator, so a failing case can be replayed. */
function random(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

const voxels = Int16Array.from({ length: 6 * 5 * 4 }, (_, i) => ((i * 37) % 500) - 100);
const seeds: Array<[string, string, Uint8Array, ((b: Uint8Array) => Uint8Array)?]> = [
  ['nifti', 'v.nii', niftiBytes({ dims: [6, 5, 4], datatype: 4, data: voxels, slope: 1.5, inter: -3 })],
  ['nifti-gz', 'v.nii.gz', gz(niftiBytes({ dims: [6, 5, 4], datatype: 4, data: voxels, version: 2 }))],
  // Damage inside a valid gzip stream, so the NIfTI-2 reader sees it rather than the CRC check.
  ['nifti2-inside-gz', 'w.nii.gz', niftiBytes({ dims: [6, 5, 4], datatype: 4, data: voxels, version: 2 }), gz],
  ['dicom', 'v.dcm', dicomBytes({ rows: 5, columns: 6, pixels: voxels.subarray(0, 30), position: [1, 2, 3], frames: 1 })],
  [
    'nrrd',
    'v.nrrd',
    nrrdBytes(
      {
        type: 'int16',
        dimension: '3',
        sizes: '6 5 4',
        endian: 'little',
        encoding: 'raw',
        space: 'left-posterior-superior',
        'space directions': '(1,0,0) (0,1,0) (0,0,2)',
      },
      bytesOf(voxels),
    ),
  ],
  [
    'metaimage',
    'v.mha',
    mhaBytes({ ObjectType: 'Image', NDims: '3', DimSize: '6 5 4', ElementType: 'MET_SHORT', ElementSpacing: '1 1 2' }, bytesOf(voxels)),
  ],
];

/** One random damage: flipped bits, overwritten runs, extreme integers, truncation or insertion. */
function mutate(bytes: Uint8Array, next: () => number): Uint8Array {
  const out = bytes.slice();
  const pick = (n: number) => Math.floor(next() * n);
  const kind = pick(6);
  const at = pick(Math.max(1, out.length));
  if (kind === 0) {
    for (let n = 1 + pick(8); n > 0; n--) out[pick(out.length)]! ^= 1 << pick(8);
    return out;
  }
  if (kind === 1) {
    const extreme = [0, 0xff, 0x7f, 0x80][pick(4)]!;
    out.fill(extreme, at, at + 1 + pick(8));
    return out;
  }
  if (kind === 2) {
    const view = new DataView(out.buffer);
    const value = [0, -1, 0x7fffffff, -0x80000000, 65535, 348, 540][pick(7)]!;
    if (at + 4 <= out.length) view.setInt32(at - (at % 2), value, pick(2) === 0);
    return out;
  }
  if (kind === 3) return out.subarray(0, pick(out.length));
  if (kind === 4) {
    const junk = Uint8Array.from({ length: 1 + pick(64) }, () => pick(256));
    return Uint8Array.from([...out.subarray(0, at), ...junk, ...out.subarray(at)]);
  }
  // Text formats: a random digit in the header becomes a huge or negative number.
  const text = Buffer.from(out).toString('latin1');
  const digits = [...text.matchAll(/\d+/g)].filter((m) => m.index! < 400);
  const target = digits[pick(Math.max(1, digits.length))];
  if (!target) return out;
  const replacement = ['999999999', '-7', '0', '1e309', 'nan'][pick(5)]!;
  return new Uint8Array(Buffer.from(text.slice(0, target.index) + replacement + text.slice(target.index! + target[0].length), 'latin1'));
}

/**
 * `cases` damaged copies of `seed` handed to `attempt`: each must give a result or a clean
 * InputError of one line, never another error. How many gave each.
 */
async function fuzzCases(
  format: string,
  seed: Uint8Array,
  cases: number,
  attempt: (damaged: Uint8Array) => Promise<void>,
): Promise<{ read: number; refused: number }> {
  const next = random(SEED ^ format.length ^ seed.length);
  let read = 0;
  let refused = 0;
  for (let n = 0; n < cases; n++) {
    try {
      await attempt(mutate(seed, next));
      read++;
    } catch (err) {
      if (!(err instanceof InputError)) throw new Error(`case ${n} of ${format} crashed: ${(err as Error).stack}`);
      expect((err as Error).message).not.toMatch(/\n/);
      refused++;
    }
  }
  if (process.env['FUZZ_VERBOSE']) console.log(format, { read, refused });
  return { read, refused };
}

describe('fuzzing the readers', () => {
  it.each(seeds)(`answers ${CASES_PER_FORMAT} mutated %s inputs with a result or a clean error`, async (format, name, seed, wrap) => {
    const limits = { maxVoxels: 4_000_000, maxInflatedBytes: 32 * 1024 * 1024 };
    const { read: converted, refused } = await fuzzCases(format, seed, CASES_PER_FORMAT, async (damaged) => {
      const input = file(name, wrap ? wrap(damaged) : damaged);
      const out = file('out');
      try {
        const { manifest } = await convert(input, out, { limits });
        expect(manifest.pages.length).toBeGreaterThan(0);
      } finally {
        rmSync(input, { force: true });
        rmSync(out, { recursive: true, force: true });
      }
    });
    expect(converted + refused).toBe(CASES_PER_FORMAT);
    expect(refused).toBeGreaterThan(0);
  });
});

describe('fuzzing the label readers', () => {
  const dims: [number, number, number] = [6, 5, 4];
  const labelsOf = Uint8Array.from({ length: 120 }, (_, i) => [0, 1, 2, 0, 3][i % 5]!);
  const caret = new TextEncoder().encode(
    '<CaretExtension><LabelTable><Label Key="1" Red="1" Green="0" Blue="0" Alpha="1"><![CDATA[spleen]]></Label><Label Key="2" Red="0" Green="1" Blue="0">liver &amp; more</Label></LabelTable></CaretExtension>',
  );
  const slicerKeys = {
    Segment0_ID: 'Segment_1',
    Segment0_Name: 'ribs',
    Segment0_Color: '0.99 0.9 0.6',
    Segment0_LabelValue: '1',
    Segment0_Layer: '0',
    Segment0_Tags: 'TerminologyEntry:ctx~SCT^1^Anatomical Structure~SCT^2^Rib~^^~ctx~^^~^^|',
    Segment1_ID: 'Segment_2',
    Segment1_Name: 'lung',
    Segment1_LabelValue: '1',
    Segment1_Layer: '1',
  };
  const layered = Uint8Array.from({ length: 240 }, (_, i) => (i % 2 === 0 ? labelsOf[i >> 1]! % 2 : Number(labelsOf[i >> 1] === 3)));
  const study = file('fuzz-study.nii', niftiBytes({ dims, datatype: 4, data: voxels }));
  const labelSeeds: Array<[string, string, Uint8Array]> = [
    [
      'seg.nrrd',
      'l.seg.nrrd',
      nrrdBytes(
        {
          type: 'unsigned char',
          dimension: '4',
          sizes: '2 6 5 4',
          kinds: 'list domain domain domain',
          encoding: 'raw',
          space: 'right-anterior-superior',
          'space directions': 'none (1,0,0) (0,1,0) (0,0,1)',
          'space origin': '(0,0,0)',
        },
        layered,
        slicerKeys,
      ),
    ],
    ['nifti with a label table', 'l.nii', niftiBytes({ dims, datatype: 2, data: labelsOf, extensions: [{ code: 30, data: caret }] })],
  ];
  // A DICOM study for the DICOM label sources: an RT structure set and a SEG with RLE frames.
  const dicomStudy = studySpec({ spacing: [1, 1] });
  const square = (z: number): Array<[number, number, number]> => [
    [10.5, 20.5, 30 + 2 * z],
    [13.5, 20.5, 30 + 2 * z],
    [13.5, 23.5, 30 + 2 * z],
    [10.5, 23.5, 30 + 2 * z],
  ];
  const rle = (packed: Uint8Array) => {
    const header = new Uint8Array(64);
    new DataView(header.buffer).setUint32(0, 1, true);
    new DataView(header.buffer).setUint32(4, 64, true);
    return Uint8Array.from([...header, packed.length - 1, ...packed]);
  };
  const frame = (slice: number) => ({ segment: 1, slice, pixels: Array.from({ length: 30 }, (_, p) => Number(p % 4 === 0)) });
  const dicomSeeds: Array<[string, string, Uint8Array]> = [
    [
      'rtstruct',
      'rt.dcm',
      rtStructBytes(dicomStudy, [{ number: 1, name: 'BODY', colour: [0, 255, 0], contours: [square(0), square(1), square(2)] }]),
    ],
    [
      'seg (RLE frames)',
      'seg.dcm',
      segBytes({
        study: dicomStudy,
        type: 'BINARY',
        segments: [{ number: 1, label: 'Liver' }],
        frames: [frame(1), frame(2)],
        encapsulated: { syntax: '1.2.840.10008.1.2.5', encode: rle },
      }),
    ],
  ];
  const dicomFolder = writeStudy(file('fuzz-dicom-study'), dicomStudy);
  it.each([...labelSeeds.map((c) => [...c, study] as const), ...dicomSeeds.map((c) => [...c, dicomFolder] as const)])(
    'answers 150 mutated %s label inputs with a result or a clean error',
    async (format, name, seed, grid) => {
      // The undamaged input reads, with its segments.
      expect((await listSegments({ labels: file(name, seed) }, grid)).segments.length).toBeGreaterThan(0);
      const { refused } = await fuzzCases(format, seed, 150, async (damaged) => {
        const input = file(name, damaged);
        try {
          await listSegments({ labels: input }, grid);
        } finally {
          rmSync(input, { force: true });
        }
      });
      expect(refused).toBeGreaterThan(0);
    },
  );
});
