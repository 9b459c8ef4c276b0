import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { convert } from '../../../scripts/make-montage/convert';
import { decodeMontage } from './decode';
import { bytesOf, gz, niftiBytes } from './fixtures';
import { indexVolume, scratch, sourceWorld } from './helpers';

const file = scratch();

/** Converts and checks that every output voxel sits at the world position its source voxel had. */
async function expectWorldPreserved(bytes: Uint8Array, dims: number[], affine: number[][]) {
  const out = file('out');
  await convert(file('in.nii', bytes), out, { bits: 16 });
  const decoded = decodeMontage(out);
  const [nx, ny, nz] = decoded.manifest.dims;
  for (let z = 0; z < nz; z++)
    for (let y = 0; y < ny; y++)
      for (let x = 0; x < nx; x++) {
        const source = decoded.physical[z * nx * ny + y * nx + x]!;
        const expected = sourceWorld(affine, dims, source);
        decoded.world(x, y, z).forEach((w, r) => expect(w).toBeCloseTo(expected[r]!, 3));
      }
  return decoded;
}

describe('NIfTI reader', () => {
  it('keeps every int16 value exactly in 16-bit pages, with scl_slope and scl_inter applied', async () => {
    const dims = [5, 4, 3];
    const data = Int16Array.from({ length: 60 }, (_, i) => ((i * 997) % 4001) - 2000);
    const out = file('out');
    await convert(file('a.nii', niftiBytes({ dims, datatype: 4, data, slope: 2, inter: -1000 })), out);
    const { physical, manifest } = decodeMontage(out);
    expect(manifest.encoding.kind).toBe('gray16');
    expect(Array.from(physical)).toEqual(Array.from(data, (v) => v * 2 - 1000));
  });

  it('stores 8-bit pages within half a quantisation step of the physical values', async () => {
    const dims = [6, 5, 4];
    const data = Float32Array.from({ length: 120 }, (_, i) => Math.sin(i) * 300 + 20.5);
    const out = file('out');
    await convert(file('f.nii.gz', gz(niftiBytes({ dims, datatype: 16, data }))), out, { bits: 8, window: [-300, 330] });
    const { physical, manifest } = decodeMontage(out);
    expect(manifest.value.window).toMatchObject({ lo: -300, hi: 330, source: 'given' });
    const step = 630 / 255;
    physical.forEach((v, i) => expect(Math.abs(v - data[i]!)).toBeLessThanOrEqual(step / 2 + 1e-9));
  });

  it('makes exact 8-bit pages when the integers fit in a byte', async () => {
    const data = Uint8Array.from({ length: 64 }, (_, i) => 10 + i * 3);
    const out = file('out');
    await convert(file('u8.nii', niftiBytes({ dims: [4, 4, 4], datatype: 2, data })), out);
    const { physical, manifest } = decodeMontage(out);
    expect(manifest.encoding.kind).toBe('gray8');
    expect(manifest.value.window?.source).toBe('range');
    expect(Array.from(physical)).toEqual(Array.from(data));
  });

  it.each([
    ['uint16', 512, Uint16Array],
    ['int32', 8, Int32Array],
    ['uint32', 768, Uint32Array],
    ['int8', 256, Int8Array],
    ['float64', 64, Float64Array],
  ] as const)('reads %s voxels', async (_name, datatype, Type) => {
    const values = Array.from({ length: 27 }, (_, i) => (i % 2 ? i * 4 : -i * 2 + 60));
    const data: ArrayBufferView = new (Type as unknown as new (v: number[]) => ArrayBufferView)(values);
    const out = file('out');
    await convert(file('t.nii', niftiBytes({ dims: [3, 3, 3], datatype, data })), out, { bits: 16 });
    const { physical } = decodeMontage(out);
    // Integers are kept exactly; floats are quantised to 16 bits (half a step of their range).
    const tolerance = Type === Float64Array ? (Math.max(...values) - Math.min(...values)) / 65535 / 2 + 1e-9 : 0;
    physical.forEach((v, i) => expect(Math.abs(v - values[i]!)).toBeLessThanOrEqual(tolerance + 1e-9));
  });

  it('reads NIfTI-2 and big-endian files', async () => {
    const data = Int16Array.from({ length: 24 }, (_, i) => i * 100 - 900);
    for (const spec of [{ version: 2 as const }, { littleEndian: false }]) {
      const out = file('out');
      await convert(file('v.nii', niftiBytes({ dims: [2, 3, 4], datatype: 4, data, ...spec })), out);
      expect(Array.from(decodeMontage(out).physical)).toEqual(Array.from(data));
    }
  });

  it('takes the first volume of a 4D series with a note, or the one --frame names', async () => {
    const data = Int16Array.from({ length: 8 * 3 }, (_, i) => Math.floor(i / 8) * 1000 + (i % 8));
    const input = file('4d.nii', niftiBytes({ dims: [2, 2, 2, 3], datatype: 4, data }));
    const first = await convert(input, file('out'));
    expect(first.notes.join(' ')).toMatch(/4D series of 3 volumes: converted volume 0/);
    const out = file('out');
    await convert(input, out, { frame: 2 });
    expect(Array.from(decodeMontage(out).physical)).toEqual([2000, 2001, 2002, 2003, 2004, 2005, 2006, 2007]);
  });

  it('converts spatial units in metres to millimetres', async () => {
    const out = file('out');
    await convert(
      file(
        'm.nii',
        niftiBytes({
          dims: [2, 2, 3],
          datatype: 4,
          data: indexVolume([2, 2, 3]),
          pixdim: [0.001, 0.002, 0.003],
          xyztUnits: 1,
          qform: { b: 0, c: 0, d: 0, offset: [0, 0, 0] },
        }),
      ),
      out,
    );
    expect(decodeMontage(out).manifest.spacing).toEqual([1, 2, 3]);
  });
});

describe('orientation into closest-canonical RAS+', () => {
  const dims = [4, 3, 5];
  const data = indexVolume(dims);

  it('follows an sform whose axes run toward left, posterior and inferior', async () => {
    const sform = [
      [-2, 0, 0, 10],
      [0, -3, 0, 20],
      [0, 0, -4, 30],
    ];
    const { manifest, physical, world } = await expectWorldPreserved(
      niftiBytes({ dims, datatype: 512, data, sform, qform: null }),
      dims,
      sform,
    );
    expect(manifest.orientation.axes).toEqual([
      [1, 0, 0],
      [0, 1, 0],
      [0, 0, 1],
    ]);
    expect(manifest.spacing).toEqual([2, 3, 4]);
    // The source's first voxel is the most right, anterior and superior: now the last on every axis.
    expect(physical[physical.length - 1]).toBe(0);
    expect(world(3, 2, 4)).toEqual([10, 20, 30]);
  });

  it('follows a qform with a rotation (voxel axes swapped) and qfac -1', async () => {
    // Quaternion (b, c, d) = (0, 0, sin 45°): 90° about z, so voxel i runs along +y and j along -x.
    const s = Math.SQRT1_2;
    const qform = { b: 0, c: 0, d: s, offset: [5, -5, 2], qfac: -1 };
    const affine = [
      [0, -1.5, 0, 5],
      [1, 0, 0, -5],
      [0, 0, -2, 2],
    ];
    const { manifest } = await expectWorldPreserved(niftiBytes({ dims, datatype: 512, data, pixdim: [1, 1.5, 2], qform }), dims, affine);
    expect(manifest.dims).toEqual([3, 4, 5]);
    expect(manifest.spacing).toEqual([1.5, 1, 2]);
  });

  it('uses the sform when both are present, as nibabel does', async () => {
    const sform = [
      [1, 0, 0, 0],
      [0, 0, 1, 0],
      [0, -1, 0, 0],
    ];
    const bytes = niftiBytes({ dims, datatype: 512, data, sform, qform: { b: 0, c: 0, d: 0, offset: [0, 0, 0] } });
    const { manifest } = await expectWorldPreserved(bytes, dims, sform);
    expect(manifest.dims).toEqual([4, 5, 3]);
  });

  it('keeps an oblique direction in the manifest', async () => {
    const a = (20 * Math.PI) / 180;
    const sform = [
      [1, 0, 0, 0],
      [0, Math.cos(a), -Math.sin(a), 0],
      [0, Math.sin(a), Math.cos(a), 0],
    ];
    const { manifest } = await expectWorldPreserved(niftiBytes({ dims, datatype: 512, data, sform, qform: null }), dims, sform);
    expect(manifest.orientation.axes[2]![1]).toBeCloseTo(-Math.sin(a), 6);
  });

  it('reads a .hdr/.img pair (NIfTI or Analyze 7.5), the .img plain or gzipped, and says when the .img is missing', async () => {
    const dims = [5, 4, 3];
    const data = Int16Array.from({ length: 60 }, (_, i) => i * 3 - 50);
    const single = niftiBytes({ dims, datatype: 4, data });
    const header = single.slice(0, 348);
    header.set([0x6e, 0x69, 0x31, 0], 344); // "ni1": the voxels are in the .img
    new DataView(header.buffer).setFloat32(108, 0, true);
    const voxels = single.subarray(new DataView(single.buffer, single.byteOffset).getFloat32(108, true));
    for (const [img, bytes] of [
      ['scan.img', voxels],
      ['scan.img.gz', gz(voxels)],
    ] as const) {
      const folder = file('pair');
      mkdirSync(folder);
      writeFileSync(join(folder, 'scan.hdr'), header);
      writeFileSync(join(folder, img), bytes);
      const out = file('out');
      await convert(join(folder, 'scan.hdr'), out);
      expect(Array.from(decodeMontage(out).physical)).toEqual(Array.from(data));
    }
    const alone = file('alone');
    mkdirSync(alone);
    writeFileSync(join(alone, 'scan.hdr'), header);
    await expect(convert(join(alone, 'scan.hdr'), file('out'))).rejects.toThrow(
      /a NIfTI \.hdr\/\.img pair, and scan\.img is not beside it/,
    );
    // Analyze 7.5 (no magic; SPM's orient and originator where NIfTI has its qform and sform codes): read unoriented, as nibabel does.
    const analyze = header.slice();
    analyze.fill(0, 344, 348);
    analyze.set([3, 1, 0, 2, 0], 252);
    writeFileSync(join(alone, 'old.hdr'), analyze);
    await expect(convert(join(alone, 'old.hdr'), file('out'))).rejects.toThrow(
      /an Analyze 7\.5 \.hdr\/\.img pair, and old\.img is not beside it/,
    );
    writeFileSync(join(alone, 'old.img'), voxels);
    const out = file('out');
    const result = await convert(join(alone, 'old.hdr'), out);
    const unoriented = file('unoriented');
    await convert(file('none.nii', niftiBytes({ dims, datatype: 4, data, qform: null })), unoriented);
    expect(decodeMontage(out).physical).toEqual(decodeMontage(unoriented).physical);
    expect(decodeMontage(out).manifest.orientation).toEqual(decodeMontage(unoriented).manifest.orientation);
    expect(result.notes.join()).toMatch(/no qform or sform: orientation assumed/);
    // A pair's header under another name is said to be one.
    writeFileSync(join(alone, 'pair.nii'), header);
    await expect(convert(join(alone, 'pair.nii'), file('out'))).rejects.toThrow(
      /holds the header of a \.hdr\/\.img pair \(NIfTI "ni1"\): give it as a \.hdr/,
    );
  });

  it('assumes the Analyze convention and says so when there is no qform or sform', async () => {
    const result = await convert(file('none.nii', niftiBytes({ dims, datatype: 512, data, qform: null })), file('out'));
    expect(result.notes.join(' ')).toMatch(/orientation assumed/);
  });
});

describe('NIfTI input that is wrong', () => {
  const good = () => niftiBytes({ dims: [3, 3, 3], datatype: 4, data: Int16Array.from({ length: 27 }, (_, i) => i) });
  const patch = (edit: (view: DataView, bytes: Uint8Array) => void) => {
    const bytes = good();
    edit(new DataView(bytes.buffer), bytes);
    return bytes;
  };
  const cases: Array<[string, Uint8Array, RegExp]> = [
    ['sizeof_hdr', patch((v) => v.setInt32(0, 123, true)), /sizeof_hdr is 123/],
    ['magic', patch((_v, b) => b.set([0x78, 0x78, 0x78], 344)), /bad NIfTI-1 magic/],
    ['dim[0]', patch((v) => v.setInt16(40, 9, true)), /dim\[0\] is 9/],
    ['zero dimension', patch((v) => v.setInt16(44, 0, true)), /dimension 2 is 0/],
    ['negative dimension', patch((v) => v.setInt16(46, -4, true)), /dimension 3 is -4/],
    ['datatype', patch((v) => v.setInt16(70, 128, true)), /datatype 128 \(RGB24\) is not supported/],
    ['unknown datatype', patch((v) => v.setInt16(70, 999, true)), /datatype 999 is not supported/],
    ['bitpix', patch((v) => v.setInt16(72, 8, true)), /bitpix 8 does not match/],
    ['vox_offset', patch((v) => v.setFloat32(108, 1e6, true)), /vox_offset 1000000 lies past the end/],
    ['pixdim', patch((v) => v.setFloat32(80, Number.NaN, true)), /pixdim holds NaN/],
    ['scaling', patch((v) => v.setFloat32(112, Number.POSITIVE_INFINITY, true)), /scl_slope\/scl_inter are not finite/],
    ['truncated', good().subarray(0, 352 + 20), /truncated/],
    ['constant', niftiBytes({ dims: [2, 2, 2], datatype: 4, data: new Int16Array(8).fill(7) }), /constant \(every voxel is 7\)/],
  ];
  it.each(cases)('refuses a bad %s with a clear message and writes nothing', async (_name, bytes, message) => {
    const out = file('out');
    await expect(convert(file('bad.nii', bytes), out)).rejects.toThrow(message);
    const { existsSync, readdirSync } = await import('node:fs');
    expect(existsSync(out)).toBe(false);
    expect(readdirSync(file('probe').replace(/\/[^/]+$/, '')).some((n) => n.includes('.partial-'))).toBe(false);
  });

  it('refuses a voxel count over the limit before allocating it', async () => {
    const bytes = patch((v) => {
      v.setInt16(42, 30000, true);
      v.setInt16(44, 30000, true);
      v.setInt16(46, 30000, true);
    });
    await expect(convert(file('huge.nii', bytes), file('out'))).rejects.toThrow(/over the limit/);
  });

  it('refuses gzip that is truncated, corrupt or inflates past the cap', async () => {
    const zipped = gz(good());
    await expect(convert(file('t.nii.gz', zipped.subarray(0, zipped.length - 12)), file('out'))).rejects.toThrow(
      /gzip stream is truncated/,
    );
    const corrupt = zipped.slice();
    corrupt[corrupt.length - 6]! ^= 0xff; // inside the CRC32 trailer
    await expect(convert(file('c.nii.gz', corrupt), file('out'))).rejects.toThrow(/gzip stream is corrupt/);
    const bomb = gz(new Uint8Array(64 * 1024 * 1024));
    await expect(convert(file('bomb.nii.gz', bomb), file('out'), { limits: { maxInflatedBytes: 8 * 1024 * 1024 } })).rejects.toThrow(
      /inflates to more than 8388608 bytes/,
    );
  });

  it('refuses a file that is not what its name says', async () => {
    await expect(convert(file('x.nii.gz', bytesOf(new TextEncoder().encode('hello world'))), file('out'))).rejects.toThrow(
      /named .gz but is not gzip/,
    );
    await expect(convert(file('x.nii', bytesOf(new TextEncoder().encode('hello world, not a header'))), file('out'))).rejects.toThrow(
      /not a NIfTI file/,
    );
    await expect(convert(file('notes.txt', bytesOf(new TextEncoder().encode('just text'))), file('out'))).rejects.toThrow(
      /not a volume this converter reads/,
    );
  });
});
