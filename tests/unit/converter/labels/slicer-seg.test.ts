import { gzipSync } from 'node:zlib';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { convert, listSegments } from '../../../../scripts/make-montage/convert';
import { decodeLabels } from '../../../../scripts/lib/montage-codes';
import { niftiBytes, nrrdBytes } from '../fixtures';
import { scratch } from '../helpers';

const file = scratch();

/** The fields of a seg.nrrd on the identity grid (RAS, 1 mm, origin 0), 3D or with `layers` first. */
function fields(dims: [number, number, number], layers = 0, encoding = 'raw'): Record<string, string> {
  const spatial = '(1,0,0) (0,1,0) (0,0,1)';
  return {
    type: 'unsigned char',
    dimension: layers ? '4' : '3',
    space: 'right-anterior-superior',
    sizes: `${layers ? `${layers} ` : ''}${dims.join(' ')}`,
    'space directions': layers ? `none ${spatial}` : spatial,
    kinds: layers ? 'list domain domain domain' : 'domain domain domain',
    encoding,
    'space origin': '(0,0,0)',
  };
}

/** The header pairs of 3D Slicer's segments, as Slicer writes them (Color 0..1, Tags with a terminology entry). */
function segmentKeys(segments: Array<{ name: string; layer?: number; value?: number; colour?: string; type?: string }>) {
  const keys: Record<string, string> = {};
  segments.forEach((s, n) => {
    keys[`Segment${n}_ID`] = `Segment_${n + 1}`;
    keys[`Segment${n}_Name`] = s.name;
    if (s.colour) keys[`Segment${n}_Color`] = s.colour;
    if (s.value !== undefined) keys[`Segment${n}_LabelValue`] = String(s.value);
    if (s.layer !== undefined) keys[`Segment${n}_Layer`] = String(s.layer);
    if (s.type)
      keys[`Segment${n}_Tags`] =
        `Segmentation.Status:inprogress|TerminologyEntry:Segmentation category and type - 3D Slicer General Anatomy list~SCT^123037004^Anatomical Structure~SCT^1^${s.type}~^^~Anatomic codes - DICOM master list~^^~^^|`;
  });
  return { ...keys, Segmentation_MasterRepresentation: 'Binary labelmap', Segmentation_ReferenceImageExtentOffset: '0 0 0' };
}

const dims: [number, number, number] = [6, 5, 4];
const count = dims[0] * dims[1] * dims[2];
const study = () => file('study.nii', niftiBytes({ dims, datatype: 4, data: Int16Array.from({ length: count }, (_, n) => n) }));

describe('3D Slicer segmentations (.seg.nrrd)', () => {
  it('takes the names, colours and terminology types from the header, keeping the label values of one layer', async () => {
    // Value 3 for x < 2, value 9 for x = 5, and a value (4) that no segment names at x = 3.
    const value = (n: number) => ({ 0: 3, 1: 3, 3: 4, 5: 9 })[n % 6] ?? 0;
    const labels = file(
      'one.seg.nrrd',
      nrrdBytes(
        fields(dims, 0, 'gzip'),
        gzipSync(Uint8Array.from({ length: count }, (_, n) => value(n))),
        segmentKeys([
          { name: 'Lunge rechts (ü)', value: 3, layer: 0, colour: '0.992157 0.909804 0.619608', type: 'Lung' },
          { name: 'tumour', value: 9, layer: 0, colour: '1 0 0.5' },
        ]),
      ),
    );
    const out = file('out');
    const { segmentations } = await convert(study(), out, {}, [{ labels }]);
    const { manifest, codes } = decodeLabels(join(out, 'labels/1'));
    expect(manifest.segments.map((s) => [s.value, s.name, s.colour, s.property, s.voxels])).toEqual([
      [3, 'Lunge rechts (ü)', [253, 232, 158], 'Lung', 2 * 5 * 4],
      [9, 'tumour', [255, 0, 128], undefined, 5 * 4],
    ]);
    for (let n = 0; n < count; n++) expect(codes[n], `voxel ${n}`).toBe({ 3: 1, 9: 2 }[value(n)] ?? 0);
    expect(segmentations[0]!.notes).toContain('a 3D Slicer segmentation of 2 segment(s)');
    expect(segmentations[0]!.notes.join()).toMatch(/20 voxel\(s\) hold values that no segment of the file names; they were left out/);
  });

  it('merges overlapping layers, the later layer showing where they overlap, with a note', async () => {
    // Layer 0: value 1 for x < 3, value 2 for x ≥ 3. Layer 1: value 1 (a sphere, say) for y = 2.
    const layer0 = (n: number) => (n % 6 < 3 ? 1 : 2);
    const layer1 = (n: number) => (Math.floor(n / 6) % 5 === 2 ? 1 : 0);
    // The layers are the fastest axis: layer 0 then layer 1 of each voxel.
    const data = Uint8Array.from({ length: 2 * count }, (_, m) => (m % 2 === 0 ? layer0(m >> 1) : layer1(m >> 1)));
    const keys = segmentKeys([
      { name: 'left', value: 1, layer: 0 },
      { name: 'right', value: 2, layer: 0 },
      { name: 'sphere', value: 1, layer: 1 },
    ]);
    const labels = file('two.seg.nrrd', nrrdBytes(fields(dims, 2), data, keys));
    const { segments, notes } = await listSegments({ labels });
    expect(segments.map((s) => [s.value, s.name, s.voxels])).toEqual([
      [1, 'left', 3 * 4 * 4],
      [2, 'right', 3 * 4 * 4],
      [3, 'sphere', 6 * 4],
    ]);
    expect(notes).toContain('a 3D Slicer segmentation of 3 segment(s) in 2 layers, merged');
    expect(notes).toContain(
      "24 voxel(s) lie in more than one segment (the file's layers overlap): each shows the segment of the later layer",
    );
  });

  it("reads Slicer's older files: a layer a segment, each of value 1, where the header states neither", async () => {
    const data = Uint8Array.from({ length: 2 * count }, (_, m) => (m % 2 === 0 ? Number((m >> 1) % 6 === 0) : Number((m >> 1) % 6 === 1)));
    const labels = file('old.seg.nrrd', nrrdBytes(fields(dims, 2), data, segmentKeys([{ name: 'a' }, { name: 'b' }])));
    const { segments, notes } = await listSegments({ labels });
    expect(segments.map((s) => [s.value, s.name, s.voxels])).toEqual([
      [1, 'a', 20],
      [2, 'b', 20],
    ]);
    expect(notes.join()).not.toMatch(/more than one segment/);
  });

  it('reads a header of hundreds of segments (over 64 KB), and says the names file is not used', async () => {
    const many = Array.from({ length: 120 }, (_, k) => ({ name: `structure ${k + 1}`, value: k + 1, layer: 0, type: 'Tissue'.repeat(40) }));
    const data = Uint8Array.from({ length: count }, (_, n) => (n % 120) + 1);
    const keys = segmentKeys(many);
    const labels = file('many.seg.nrrd', nrrdBytes(fields(dims), data, keys));
    expect(Object.entries(keys).join('\n').length).toBeGreaterThan(64 * 1024);
    const names = file('names.json', new TextEncoder().encode('{"1": "ignored"}'));
    const { segments, notes } = await listSegments({ labels, names });
    expect(segments).toHaveLength(120);
    expect(segments[0]).toMatchObject({ value: 1, name: 'structure 1' });
    expect(notes).toContain('the names file was not used: the 3D Slicer segmentation names and colours its segments');
  });

  it.each([
    [
      'a segment in a layer the file lacks',
      fields(dims),
      segmentKeys([{ name: 'a', layer: 1, value: 1 }]),
      /segment 0 is in layer 1, but the file holds 1 layer\(s\)/,
    ],
    [
      'two segments of one value in one layer',
      fields(dims),
      segmentKeys([
        { name: 'a', layer: 0, value: 2 },
        { name: 'b', layer: 0, value: 2 },
      ]),
      /segments "a" and "b" are both value 2 of layer 0/,
    ],
    [
      'the background as a segment',
      fields(dims),
      segmentKeys([{ name: 'a', layer: 0, value: 0 }]),
      /label value 0, which is the background/,
    ],
    ['a label value that is no number', fields(dims), segmentKeys([{ name: 'a', layer: 0, value: Number.NaN }]), /label value is "NaN"/],
  ])('refuses %s, saying so', async (_, header, keys, message) => {
    const labels = file('bad.seg.nrrd', nrrdBytes(header, new Uint8Array(count), keys));
    await expect(listSegments({ labels })).rejects.toThrow(message);
  });

  it('refuses the single voxel Slicer writes for a segmentation without segments', async () => {
    const labels = file(
      'empty.seg.nrrd',
      nrrdBytes(fields([1, 1, 1]), new Uint8Array(1), { Segment0_ID: 'Segment_1', Segment0_Name: 'a' }),
    );
    await expect(listSegments({ labels })).rejects.toThrow(/holds no segment data/);
  });

  it('reads a NRRD label map without segment pairs as before (default names)', async () => {
    const labels = file(
      'plain.nrrd',
      nrrdBytes(
        fields(dims),
        Uint8Array.from({ length: count }, (_, n) => n % 2),
        { Other_Key: 'x' },
      ),
    );
    const { segments, notes } = await listSegments({ labels });
    expect(segments.map((s) => [s.value, s.name])).toEqual([[1, 'Segment 1']]);
    expect(notes.join()).not.toMatch(/Slicer/);
  });
});
