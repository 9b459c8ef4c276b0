import { gzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { caretLabelTable } from '../../../../converter/labels/caret-labels';
import { listSegments } from '../../../../scripts/make-montage/convert';
import { niftiBytes } from '../fixtures';
import { scratch } from '../helpers';

const file = scratch();

/** The XML TotalSegmentator writes into its multi-label output's extension (labels as it lists them). */
function totalSegmentatorXml(labels: Array<[number, string, [number, number, number]]>): string {
  const body = labels
    .map(
      ([key, name, [r, g, b]]) =>
        `<Label Key="${key}" Red="${r / 255}" Green="${g / 255}" Blue="${b / 255}" Alpha="1"><![CDATA[${name}]]></Label>`,
    )
    .join('\n');
  return `<?xml version="1.0" encoding="UTF-8"?> <CaretExtension>  <Date><![CDATA[2013-07-14T05:45:09]]></Date>   <VolumeInformation Index="0">   <LabelTable>\n${body}\n  </LabelTable>  <StudyMetaDataLinkSet>  </StudyMetaDataLinkSet>  <VolumeType><![CDATA[Label]]></VolumeType>   </VolumeInformation></CaretExtension>\n              `;
}

describe('Caret label tables', () => {
  it('reads each label: key, name (CDATA or text with entities) and colour', () => {
    const table = caretLabelTable(
      '<CaretExtension><LabelTable>' +
        '<Label Key="0" Red="0" Green="0" Blue="0" Alpha="0"><![CDATA[???]]></Label>' +
        '<Label Key="1" Red="1" Green="0" Blue="0.5" Alpha="1"><![CDATA[spleen]]></Label>' +
        '<Label Key="7" Red="x" Green="0" Blue="0">Vena cava &amp; aorta &#233;</Label>' +
        '<Label Key="-2" Red="0" Green="0" Blue="0">negative</Label>' +
        '<Label Key="9" Red="0" Green="0" Blue="0"></Label>' +
        '</LabelTable></CaretExtension>',
    );
    expect([...table!]).toEqual([
      [1, { name: 'spleen', colour: [255, 0, 128] }],
      [7, { name: 'Vena cava & aorta é' }],
    ]);
  });

  it('finds none without a label table, or with no named label', () => {
    expect(caretLabelTable('<CaretExtension><VolumeInformation/></CaretExtension>')).toBeNull();
    expect(caretLabelTable('<LabelTable><Label Key="0">background</Label></LabelTable>')).toBeNull();
  });
});

describe('a NIfTI label map with its own label table (TotalSegmentator --ml)', () => {
  const dims = [4, 3, 2];
  const data = Uint8Array.from({ length: 24 }, (_, n) => [0, 1, 2, 5][n % 4]!);
  const xml = totalSegmentatorXml([
    [1, 'spleen', [255, 0, 0]],
    [2, 'kidney_right', [0, 255, 0]],
    [3, 'kidney_left', [0, 0, 255]],
    [5, 'liver', [255, 0, 255]],
  ]);
  const withTable = (code: number, version: 1 | 2 = 1) =>
    niftiBytes({
      dims,
      datatype: 2,
      data,
      version,
      // Another group's extension first: the walk goes on past it.
      extensions: [
        { code: 4, data: new TextEncoder().encode('<afni/>') },
        { code, data: new TextEncoder().encode(xml) },
      ],
    });

  it.each([
    ['code 0, as TotalSegmentator writes it, gzipped', gzipSync(withTable(0)), 'seg.nii.gz'],
    ['code 30, as Caret writes it', withTable(30), 'seg.nii'],
    ['in a NIfTI-2 file', withTable(0, 2), 'seg2.nii'],
  ])('names and colours the segments from it (%s)', async (_, bytes, name) => {
    const { segments, notes } = await listSegments({ labels: file(name, bytes) });
    expect(segments.map((s) => [s.value, s.name, s.colour, s.voxels])).toEqual([
      [1, 'spleen', [255, 0, 0], 6],
      [2, 'kidney_right', [0, 255, 0], 6],
      [5, 'liver', [255, 0, 255], 6],
    ]);
    expect(notes).toContain("names and colours from the label map's own label table (a NIfTI extension)");
    expect(notes.join()).toMatch(/1 named label\(s\) do not occur in the label map \(3\)/);
  });

  it('lets a names file given beside it win, with a note', async () => {
    const names = file('names.json', new TextEncoder().encode('{"1": "milt"}'));
    const { segments, notes } = await listSegments({ labels: file('seg.nii', withTable(0)), names });
    expect(segments[0]!.name).toBe('milt');
    expect(notes).toContain("the label map's own label table (a NIfTI extension) was not used: the names file names its labels");
  });

  it('reads the voxels past an extension of a negative or oversized size, naming the segments by default', async () => {
    for (const size of [-16, 1 << 20, 12]) {
      const bytes = withTable(0);
      new DataView(bytes.buffer).setInt32(352 + 16, size, true);
      const { segments } = await listSegments({ labels: file('bad-ext.nii', bytes) });
      expect(
        segments.map((s) => s.name),
        `size ${size}`,
      ).toEqual(['Segment 1', 'Segment 2', 'Segment 5']);
    }
  });
});
