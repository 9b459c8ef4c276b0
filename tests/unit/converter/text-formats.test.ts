import { writeFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { deflateSync, gzipSync } from 'node:zlib';
import { convert } from '../../../scripts/make-montage/convert';
import { decodeMontage } from './decode';
import { bytesOf, mhaBytes, nrrdBytes } from './fixtures';
import { indexVolume, scratch } from './helpers';

const file = scratch();
const dims = [4, 3, 2];
const data = indexVolume(dims);
const raw = bytesOf(data);

describe('MetaImage', () => {
  const header = {
    ObjectType: 'Image',
    NDims: '3',
    DimSize: '4 3 2',
    ElementSpacing: '0.5 0.5 2',
    ElementType: 'MET_USHORT',
    BinaryDataByteOrderMSB: 'False',
  };

  it('reads an .mha with inline data, LPS directions turned into RAS', async () => {
    const out = file('out');
    await convert(file('v.mha', mhaBytes({ ...header, Offset: '10 20 30', TransformMatrix: '1 0 0 0 1 0 0 0 1' }, raw)), out);
    const { manifest, physical, world } = decodeMontage(out);
    expect(manifest.spacing).toEqual([0.5, 0.5, 2]);
    // LPS +x and +y point left and posterior: both axes are reversed into RAS order.
    expect(physical[0]).toBe(data[3 + 2 * 4]);
    expect(world(3, 2, 0)).toEqual([-10, -20, 30]);
  });

  it('reads zlib-compressed data and a detached .raw file', async () => {
    const out = file('out');
    await convert(file('z.mha', mhaBytes({ ...header, CompressedData: 'True' }, new Uint8Array(deflateSync(raw)))), out);
    expect(decodeMontage(out).manifest.dims).toEqual([4, 3, 2]);
    const rawPath = file('volume.raw', raw);
    const name = rawPath.split('/').pop()!;
    const mhd = file('v.mhd');
    writeFileSync(
      mhd,
      `${Object.entries(header)
        .map(([k, v]) => `${k} = ${v}`)
        .join('\n')}\nElementDataFile = ${name}\n`,
    );
    const out2 = file('out');
    await convert(mhd, out2);
    expect(Array.from(decodeMontage(out2).physical).sort((a, b) => a - b)).toEqual(Array.from(data));
  });

  it('skips HeaderSize bytes before the voxels, -1 meaning the voxels are the last bytes', async () => {
    const junk = new Uint8Array(9).fill(0xab);
    const padded = new Uint8Array([...junk, ...raw]);
    const read = async (fields: Record<string, string>, body: Uint8Array) => {
      const out = file('out');
      await convert(file('h.mha', mhaBytes({ ...header, ...fields }, body)), out);
      return decodeMontage(out).physical;
    };
    const plain = await read({}, raw);
    expect(await read({ HeaderSize: '9' }, padded)).toEqual(plain);
    expect(await read({ HeaderSize: '-1' }, padded)).toEqual(plain);
    expect(await read({ HeaderSize: '9', CompressedData: 'True' }, new Uint8Array([...junk, ...deflateSync(raw)]))).toEqual(plain);
    await expect(convert(file('n.mha', mhaBytes({ ...header, HeaderSize: '-1' }, raw.subarray(1))), file('out'))).rejects.toThrow(
      /the data are 47 bytes, fewer than the 48 the header's sizes need/,
    );
    await expect(
      convert(file('c.mha', mhaBytes({ ...header, HeaderSize: '-1', CompressedData: 'True' }, raw)), file('out')),
    ).rejects.toThrow(/HeaderSize must be a non-negative integer, or -1 for uncompressed data/);
  });

  it('refuses a header that points outside its folder, truncated data and unknown types', async () => {
    const mhd = file('evil.mhd');
    writeFileSync(
      mhd,
      `${Object.entries(header)
        .map(([k, v]) => `${k} = ${v}`)
        .join('\n')}\nElementDataFile = ../../etc/passwd\n`,
    );
    await expect(convert(mhd, file('out'))).rejects.toThrow(/outside its folder/);
    await expect(convert(file('t.mha', mhaBytes(header, raw.subarray(0, 10))), file('out'))).rejects.toThrow(/truncated/);
    await expect(convert(file('u.mha', mhaBytes({ ...header, ElementType: 'MET_LONG_LONG' }, raw)), file('out'))).rejects.toThrow(
      /ElementType MET_LONG_LONG is not supported/,
    );
  });
});

describe('NRRD', () => {
  const header = {
    type: 'uint16',
    dimension: '3',
    sizes: '4 3 2',
    endian: 'little',
    encoding: 'raw',
    space: 'right-anterior-superior',
    'space directions': '(0.5,0,0) (0,0.5,0) (0,0,2)',
    'space origin': '(1,2,3)',
  };

  it('reads raw RAS data as it is', async () => {
    const out = file('out');
    await convert(file('v.nrrd', nrrdBytes(header, raw)), out);
    const { physical, world } = decodeMontage(out);
    expect(Array.from(physical)).toEqual(Array.from(data));
    expect(world(1, 1, 1)).toEqual([1.5, 2.5, 5]);
  });

  it('reads gzip data in the LPS frame and big-endian data', async () => {
    const out = file('out');
    await convert(
      file('g.nrrd', nrrdBytes({ ...header, encoding: 'gzip', space: 'left-posterior-superior' }, new Uint8Array(gzipSync(raw)))),
      out,
    );
    expect(decodeMontage(out).physical[0]).toBe(data[3 + 2 * 4]);
    const swapped = raw.slice();
    for (let i = 0; i < swapped.length; i += 2) [swapped[i], swapped[i + 1]] = [swapped[i + 1]!, swapped[i]!];
    const out2 = file('out');
    await convert(file('be.nrrd', nrrdBytes({ ...header, endian: 'big' }, swapped)), out2);
    expect(Array.from(decodeMontage(out2).physical)).toEqual(Array.from(data));
  });

  it('takes one volume of a 4D file', async () => {
    const four = new Uint16Array(48).map((_, i) => (i < 24 ? 5 : i));
    const out = file('out');
    const result = await convert(
      file(
        '4d.nrrd',
        nrrdBytes({ ...header, dimension: '4', sizes: '4 3 2 2', 'space directions': '(0.5,0,0) (0,0.5,0) (0,0,2) none' }, bytesOf(four)),
      ),
      out,
      { frame: 1 },
    );
    expect(result.notes.join()).toMatch(/converted volume 1/);
    expect(decodeMontage(out).physical[0]).toBe(24);
  });

  it('takes one volume of a 4D file whose frames are its first axis (a DWI), by its space directions or its kinds', async () => {
    // Interleaved: voxel i of frame f is element 2i + f; frame 0 is constant, frame 1 the index volume.
    const interleaved = new Uint16Array(2 * data.length);
    data.forEach((v, i) => ((interleaved[2 * i] = 5), (interleaved[2 * i + 1] = v)));
    for (const fields of [
      { 'space directions': 'none (0.5,0,0) (0,0.5,0) (0,0,2)' },
      { 'space directions': undefined, spacings: 'nan 0.5 0.5 2', kinds: 'list domain domain domain' },
    ]) {
      const out = file('out');
      const four = Object.fromEntries(
        Object.entries({ ...header, dimension: '4', sizes: '2 4 3 2', ...fields }).filter(([, v]) => v !== undefined),
      );
      await convert(file('dwi.nrrd', nrrdBytes(four as Record<string, string>, bytesOf(interleaved))), out, { frame: 1 });
      const { physical, manifest } = decodeMontage(out);
      expect(manifest.dims).toEqual([4, 3, 2]);
      expect(manifest.spacing).toEqual([0.5, 0.5, 2]);
      expect(Array.from(physical)).toEqual(Array.from(data));
    }
    await expect(
      convert(
        file(
          'mid.nrrd',
          nrrdBytes(
            { ...header, dimension: '4', sizes: '4 2 3 2', 'space directions': '(0.5,0,0) none (0,0.5,0) (0,0,2)' },
            bytesOf(interleaved),
          ),
        ),
        file('out'),
      ),
    ).rejects.toThrow(/non-spatial axis first or last, not axis 1/);
  });

  it('skips lines before the data (before decompressing) and bytes after, -1 meaning the data are the last bytes', async () => {
    const read = async (name: string, fields: Record<string, string>, body: Uint8Array) => {
      const out = file('out');
      await convert(file(name, nrrdBytes({ ...header, ...fields }, body)), out);
      return Array.from(decodeMontage(out).physical);
    };
    const text = new TextEncoder().encode('this line\nand this one\n');
    const gz = new Uint8Array(gzipSync(raw));
    expect(await read('l.nrrd', { encoding: 'gzip', 'line skip': '2' }, new Uint8Array([...text, ...gz]))).toEqual(Array.from(data));
    const junk = new Uint8Array(7).fill(0xee);
    expect(await read('b.nrrd', { byteskip: '7' }, new Uint8Array([...junk, ...raw]))).toEqual(Array.from(data));
    expect(await read('e.nrrd', { 'byte skip': '-1' }, new Uint8Array([...junk, ...raw]))).toEqual(Array.from(data));
    const gzTail = new Uint8Array(gzipSync(new Uint8Array([...junk, ...raw])));
    expect(await read('g.nrrd', { encoding: 'gzip', 'byte skip': '-1' }, gzTail)).toEqual(Array.from(data));
    await expect(convert(file('m.nrrd', nrrdBytes({ ...header, 'byte skip': '-5' }, raw)), file('out'))).rejects.toThrow(
      /byte skip must be a non-negative integer, or -1/,
    );
    await expect(convert(file('s.nrrd', nrrdBytes({ ...header, 'byte skip': '-1' }, raw.subarray(2))), file('out'))).rejects.toThrow(
      /the data are 46 bytes, fewer than the 48 the header's sizes need/,
    );
    await expect(convert(file('t.nrrd', nrrdBytes({ ...header, 'line skip': '3' }, text)), file('out'))).rejects.toThrow(
      /the data ends before its 3 skipped lines/,
    );
  });

  it('refuses unsupported encodings and sizes that do not match', async () => {
    await expect(convert(file('a.nrrd', nrrdBytes({ ...header, encoding: 'bzip2' }, raw)), file('out'))).rejects.toThrow(
      /encoding bzip2 is not supported/,
    );
    await expect(convert(file('b.nrrd', nrrdBytes({ ...header, sizes: '4 3' }, raw)), file('out'))).rejects.toThrow(
      /do not match dimension 3/,
    );
  });
});
