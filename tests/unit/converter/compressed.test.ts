import { spawnSync } from 'node:child_process';
import { mkdirSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { convert } from '../../../scripts/make-montage/convert';
import { InputError } from '../../../converter/errors';
import { decodeRle } from '../../../converter/codecs/rle';
import { replacePadding, toStored } from '../../../converter/readers/dicom-pixels';
import { makeCompressedFixtures, type Fixture } from './compressed-fixtures';
import { decodeMontage } from './decode';
import { dicomBytes } from './fixtures';
import { scratch } from './helpers';

const file = scratch();
let made: Awaited<ReturnType<typeof makeCompressedFixtures>>;
/** Each uncompressed source converted once: what every lossless twin must equal. */
const originals = new Map<string, Float64Array>();

beforeAll(async () => {
  made = await makeCompressedFixtures(file('fixtures'));
  for (const source of Object.values(made.sources)) {
    const out = file('original');
    await convert(source, out);
    originals.set(source, decodeMontage(out).physical);
  }
}, 300_000);

const fixture = (name: string): Fixture => made.fixtures.find((f) => f.name === name)!;
const syntaxOf = (dir: string) => {
  const bytes = readFileSync(join(dir, readdirSync(dir)[0]!));
  const at = Buffer.from(bytes).indexOf('1.2.840.10008.1.2', 132);
  return Buffer.from(bytes.subarray(at, at + 26))
    .toString('latin1')
    .replace(/[^0-9.].*$/, '');
};

describe('compressed DICOM, each syntax from a fixture made by dcmtk, gdcm or OpenJPH', () => {
  const lossless = ['rle', 'rle-mr', 'deflated', 'jpeg-lossless-14', 'jpeg-lossless-sv1', 'jpeg-ls', 'j2k', 'htj2k'];
  for (const name of lossless) {
    it(`${name}: converts to exactly the voxels of the uncompressed original, not flagged lossy`, async () => {
      const f = fixture(name);
      expect(syntaxOf(f.dir)).toBe(f.syntax);
      const out = file(name);
      const { manifest } = await convert(f.dir, out);
      expect(manifest.lossyCompression).toBeUndefined();
      const physical = decodeMontage(out).physical;
      expect(physical.length).toBe(originals.get(f.source)!.length);
      expect(Array.from(physical)).toEqual(Array.from(originals.get(f.source)!));
    });
  }

  for (const name of ['jpeg-ls-near', 'j2k-lossy', 'jpeg-baseline', 'jpeg-extended']) {
    it(`${name}: converts close to the original, flagged lossy in the manifest`, async () => {
      const f = fixture(name);
      expect(syntaxOf(f.dir)).toBe(f.syntax);
      const out = file(name);
      const { manifest, notes } = await convert(f.dir, out);
      expect(manifest.lossyCompression).toMatch(/JPEG/);
      expect(notes.join(' ')).toMatch(/lossy-compressed source/);
      const physical = decodeMontage(out).physical;
      const original = originals.get(f.source)!;
      let error = 0;
      let range = 0;
      for (let i = 0; i < original.length; i++) {
        error += Math.abs(physical[i]! - original[i]!);
        range = Math.max(range, Math.abs(original[i]!));
      }
      // Near the original on average (within 2 % of its range), and not identical: the loss is real.
      expect(error / original.length).toBeLessThan(0.02 * range);
      expect(error).toBeGreaterThan(0);
    });
  }

  it("JPEG lossless: the last pixel is exact where the decoder's read-ahead meets the end marker", async () => {
    // Images of these sizes and backgrounds end in a short last code that the decoder (unpatched)
    // took for the marker, giving 0 for the last pixel (found by trying sizes 8 to 40).
    for (const [size, background] of [
      [10, 100],
      [17, 100],
      [28, 100],
      [31, -2048],
    ] as const) {
      const n = size * size;
      const pixels = Int16Array.from({ length: n }, (_, i) => (i < n / 2 ? ((i * 37) % 200) - 100 + background : background));
      const plain = file(`plain-${size}.dcm`, dicomBytes({ rows: size, columns: size, pixels, position: [0, 0, 0] }));
      const compressed = file(`jpll-${size}.dcm`);
      expect(spawnSync('dcmcjpeg', ['+e1', plain, compressed]).status).toBe(0);
      const [a, b] = [file(`plain-${size}`), file(`jpll-${size}`)];
      await convert(plain, a);
      await convert(compressed, b);
      expect(Array.from(decodeMontage(b).physical), `${size}×${size}`).toEqual(Array.from(decodeMontage(a).physical));
    }
  });
});

describe('malformed compressed frames', () => {
  /** The files of a fixture with the codestream cut or damaged: each conversion ends in a plain InputError (or succeeds), never another error. */
  const damaged = (name: string, how: string, mutate: (bytes: Uint8Array, n: number) => Uint8Array, count: number) =>
    it(`${name} ${how}: ${count} damaged copies are refused cleanly or read`, async () => {
      const f = fixture(name);
      const files = readdirSync(f.dir).sort();
      const first = readFileSync(join(f.dir, files[0]!));
      for (let n = 0; n < count; n++) {
        const dir = file(`${name}-bad`);
        mkdirSync(dir);
        writeFileSync(join(dir, files[0]!), mutate(new Uint8Array(first), n));
        for (const other of files.slice(1)) writeFileSync(join(dir, other), readFileSync(join(f.dir, other)));
        try {
          await convert(dir, file('out'));
        } catch (err) {
          expect(err, String((err as Error).stack)).toBeInstanceOf(InputError);
          // A codec's exception is an address in its memory: not a reason to show anyone.
          expect((err as Error).message).not.toMatch(/\(\d+\)/);
        }
      }
    }, 120_000);
  // Cut the file short at points through the codestream, and flip bytes inside it.
  const cut = (bytes: Uint8Array, n: number) => bytes.slice(0, Math.floor(bytes.length * (0.5 + n / 40)));
  const flip = (bytes: Uint8Array, n: number) => {
    const out = bytes.slice();
    let state = 7 + n * 7919;
    for (let k = 0; k < 8; k++) {
      state = (Math.imul(state, 1103515245) + 12345) >>> 0;
      // Within the last third: the pixel data, past the header.
      const at = Math.floor(bytes.length * (2 / 3) + ((state >>> 8) % Math.floor(bytes.length / 3)));
      out[at] = out[at]! ^ (1 + (state & 0x7f));
    }
    return out;
  };
  for (const name of ['rle', 'deflated', 'jpeg-lossless-14', 'jpeg-ls', 'j2k', 'htj2k', 'jpeg-baseline']) {
    damaged(name, 'cut short', cut, 12);
    damaged(name, 'with flipped bytes', flip, 12);
  }

  it('refuses 12-bit JPEG (extended process 4) with the reason, where the decoder only says an address', async () => {
    const pixels = Uint16Array.from({ length: 32 * 32 }, (_, i) => (i * 97) % 4096);
    const plain = file('mr12.dcm', dicomBytes({ rows: 32, columns: 32, pixels, bitsStored: 12, position: [0, 0, 0] }));
    const compressed = file('mr12-jpeg.dcm');
    expect(spawnSync('dcmcjpeg', ['+ee', plain, compressed]).status).toBe(0);
    await expect(convert(compressed, file('out'))).rejects.toThrow(
      /12-bit JPEG \(extended process\) frames are not supported; decompress the study first/,
    );
  });
});

describe('pixel semantics', () => {
  it('masks bits above the bits stored and extends the sign from the highest stored bit', () => {
    // 12 bits stored in 16: 0xF005 is 5 with overlay bits; 0x0FFB is -5 when signed.
    const unsigned = toStored(Uint16Array.from([0xf005, 0x0ffb]), {
      bitsAllocated: 16,
      bitsStored: 12,
      signed: false,
      inverted: false,
      type: 'uint16',
    });
    expect(Array.from(unsigned)).toEqual([5, 4091]);
    const signed = toStored(Int16Array.from([0x0ffb, 0x7005]), {
      bitsAllocated: 16,
      bitsStored: 12,
      signed: true,
      inverted: false,
      type: 'int16',
    });
    expect(Array.from(signed)).toEqual([-5, 5]);
  });

  it('turns MONOCHROME1 over within the stored range, so high values are bright', () => {
    expect(
      Array.from(
        toStored(Uint16Array.from([0, 100, 4095]), { bitsAllocated: 16, bitsStored: 12, signed: false, inverted: true, type: 'uint16' }),
      ),
    ).toEqual([4095, 3995, 0]);
    expect(
      Array.from(
        toStored(Int16Array.from([-2048, 0, 2047]), { bitsAllocated: 16, bitsStored: 12, signed: true, inverted: true, type: 'int16' }),
      ),
    ).toEqual([2047, -1, -2048]);
  });

  it('sets padding to the smallest value that is not padding', () => {
    const data = Int16Array.from([-2000, -1000, 40, -2000, 900]);
    expect(replacePadding(data, [-2000, -2000])).toBe(2);
    expect(Array.from(data)).toEqual([-1000, -1000, 40, -1000, 900]);
  });

  it('reads a MONOCHROME1 series with padding and 12 bits stored as a clinician expects', async () => {
    const folder = file('mono1');
    mkdirSync(folder);
    for (let z = 0; z < 3; z++) {
      // Stored 12-bit values with overlay noise above; 0 is padding.
      const pixels = Uint16Array.from({ length: 12 }, (_, i) => (i === 0 ? 0 : 1000 + 10 * i + z) | 0xf000);
      writeFileSync(
        join(folder, `s${z}.dcm`),
        dicomBytes({ rows: 3, columns: 4, pixels, position: [0, 0, z], bitsStored: 12, photometric: 'MONOCHROME1', paddingValue: 0 }),
      );
    }
    const out = file('mono1-out');
    const { notes } = await convert(folder, out);
    expect(notes.join(' ')).toMatch(/MONOCHROME1 pixels inverted/);
    expect(notes.join(' ')).toMatch(/3 padding voxels/);
    const { physical } = decodeMontage(out);
    // Inverted: 4095 - v (overlay bits gone); the padding (inverted to 4095, the brightest) becomes the darkest real value.
    const real = Array.from({ length: 33 }, (_, k) => 4095 - (1000 + 10 * (1 + (k % 11)) + Math.floor(k / 11)));
    const darkest = Math.min(...real);
    expect(Array.from(physical).sort((a, b) => a - b)).toEqual([...real, darkest, darkest, darkest].sort((a, b) => a - b));
  });

  it('refuses colour images with a plain line', async () => {
    const path = file(
      'rgb.dcm',
      dicomBytes({ rows: 2, columns: 2, pixels: new Uint8Array(12), position: [0, 0, 0], photometric: 'RGB', samplesPerPixel: 3 }),
    );
    await expect(convert(path, file('out'))).rejects.toThrow(
      /is a colour image \(RGB, 3 samples per pixel\); Tessera reads grayscale volumes only/,
    );
  });

  it('applies per-frame rescale in an enhanced multi-frame file', async () => {
    const frames = 3;
    const pixels = Int16Array.from({ length: 2 * 2 * frames }, (_, i) => 10 + i);
    const path = file(
      'enhanced.dcm',
      dicomBytes({
        rows: 2,
        columns: 2,
        pixels,
        position: [0, 0, 0],
        frames,
        framePositions: [
          [0, 0, 0],
          [0, 0, 1],
          [0, 0, 2],
        ],
        frameRescales: [
          [1, 0],
          [2, -10],
          [1, 100],
        ],
        modality: 'CT',
      }),
    );
    const out = file('enhanced-out');
    const { notes } = await convert(path, out);
    expect(notes.join(' ')).toMatch(/frames carry different rescale values/);
    const { physical } = decodeMontage(out);
    // Physical values per frame, then stored at 16 bits over their range (within a step of it).
    const expected = [10, 11, 12, 13, 2 * 14 - 10, 2 * 15 - 10, 2 * 16 - 10, 2 * 17 - 10, 118, 119, 120, 121];
    // (Each frame's four voxels in any order: the slices are turned into RAS.)
    for (let z = 0; z < frames; z++) {
      const got = Array.from(physical.subarray(4 * z, 4 * z + 4)).sort((a, b) => a - b);
      expected.slice(4 * z, 4 * z + 4).forEach((v, i) => expect(Math.abs(got[i]! - v)).toBeLessThan(0.01));
    }
  });
});

describe('tilted multi-frame files', () => {
  it('are refused with their angle, as tilted series are', async () => {
    const path = file(
      'tilted.dcm',
      dicomBytes({
        rows: 2,
        columns: 2,
        pixels: new Int16Array(12),
        position: [0, 0, 0],
        frames: 3,
        framePositions: [
          [0, 0, 0],
          [0, 0.2, 2.5],
          [0, 0.4, 5],
        ],
        modality: 'CT',
      }),
    );
    await expect(convert(path, file('out'))).rejects.toThrow(/is tilted: its slices advance 4\.6° off their own normal/);
  });
});

describe('RLE (PS3.5 Annex G)', () => {
  it('decodes literal and replicate runs, most significant plane first', () => {
    const header = new Uint8Array(64);
    const view = new DataView(header.buffer);
    view.setUint32(0, 2, true);
    view.setUint32(4, 64, true);
    // High bytes: a run of 3 × 0x01, then one literal 0x02. Low bytes: literals 10, 20, 30, 40.
    const high = [-2 & 0xff, 0x01, 0, 0x02];
    view.setUint32(8, 64 + high.length, true);
    const low = [3, 10, 20, 30, 40];
    const frame = Uint8Array.from([...header, ...high, ...low]);
    const out = new Uint16Array(decodeRle(frame, 4, 2).buffer);
    expect(Array.from(out)).toEqual([0x010a, 0x0114, 0x011e, 0x0228]);
  });

  it('refuses a segment that runs past its frame or its pixels', () => {
    const header = new Uint8Array(64);
    new DataView(header.buffer).setUint32(0, 1, true);
    new DataView(header.buffer).setUint32(4, 64, true);
    expect(() => decodeRle(Uint8Array.from([...header, 5, 1, 2]), 4, 1)).toThrow(/overruns/);
    expect(() => decodeRle(Uint8Array.from([...header, 1, 1, 2]), 4, 1)).toThrow(/truncated/);
    expect(() => decodeRle(header.subarray(0, 10), 4, 1)).toThrow(/header is truncated/);
  });
});
