import { describe, expect, it } from 'vitest';
import { labelCodes, labelValues } from '../../../../converter/labels/codes';
import { diagonalAffine, type Volume, type VoxelArray } from '../../../../converter/volume';

const volume = (data: VoxelArray, slope = 1, intercept = 0): Volume => ({
  dims: [data.length, 1, 1],
  data,
  affine: diagonalAffine([1, 1, 1]),
  slope,
  intercept,
  unit: '',
  modality: 'OT',
  notes: [],
});

describe('label codes', () => {
  it('gives the distinct non-zero values codes 1..n in ascending order, whatever the values', () => {
    const { codes, values } = labelCodes(volume(Int32Array.from([0, 70000, 5, -3, 5, 0, 1000, 70000])));
    expect(values).toEqual([-3, 5, 1000, 70000]);
    expect([...codes]).toEqual([0, 4, 2, 1, 2, 0, 3, 4]);
    expect(codes).toBeInstanceOf(Uint8Array);
  });

  it('reads float label maps whose values are all integers, and the scaling a header gives', () => {
    expect(labelValues(volume(Float32Array.from([0, 2, 2, 1])))).toEqual([1, 2]);
    expect(labelValues(volume(Uint8Array.from([0, 1, 2]), 10, 0))).toEqual([10, 20]);
  });

  it('refuses a float that is not an integer, naming it', () => {
    expect(() => labelValues(volume(Float32Array.from([0, 1, 1.5])))).toThrow(/1\.5, which is not an integer label/);
  });

  it('takes 16-bit codes above 255 segments and refuses more than 65,535 labels', () => {
    const many = labelCodes(volume(Uint16Array.from({ length: 300 }, (_, i) => i)));
    expect(many.codes).toBeInstanceOf(Uint16Array);
    expect(many.values).toHaveLength(299);
    expect(many.codes[299]).toBe(299);
    expect(() => labelValues(volume(Uint32Array.from({ length: 65537 }, (_, i) => i)))).toThrow(/more than 65535 distinct labels/);
    expect(labelValues(volume(Uint32Array.from({ length: 65536 }, (_, i) => i)))).toHaveLength(65535);
  });

  it('refuses a label map without any label', () => {
    expect(() => labelValues(volume(new Uint8Array(8)))).toThrow(/no label/);
  });
});
