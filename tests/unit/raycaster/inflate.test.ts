import { constants, deflateRawSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { canInflate, InflateError, inflateRows } from '../../../site/src/raycaster/inflate';

/** A seeded generator (xorshift32), so every run makes the same bytes. */
function random(seed: number): () => number {
  let s = seed >>> 0 || 1;
  return () => {
    s ^= s << 13;
    s ^= s >>> 17;
    s ^= s << 5;
    return (s >>> 0) / 2 ** 32;
  };
}

/** Bytes as images are: runs, ramps, noise and repeats at every distance up to 32 KiB. */
function imageLike(n: number, seed: number): Uint8Array {
  const next = random(seed);
  const out = new Uint8Array(n);
  for (let i = 0; i < n; ) {
    const kind = next();
    const len = Math.min(n - i, 1 + Math.floor(next() * 600));
    for (let k = 0; k < len; k++, i++) {
      if (kind < 0.3) out[i] = 0;
      else if (kind < 0.5) out[i] = (i >> 3) & 255;
      else if (kind < 0.7) out[i] = Math.floor(next() * 256);
      else {
        const back = 1 + Math.floor(next() * Math.min(i || 1, 32768));
        out[i] = i >= back ? out[i - back]! : 7;
      }
    }
  }
  return out;
}

/** A stream cut into parts of random sizes (some of one byte). */
function split(stream: Uint8Array, seed: number): Uint8Array[] {
  const next = random(seed);
  const parts: Uint8Array[] = [];
  for (let at = 0; at < stream.length; ) {
    const size = next() < 0.1 ? 1 : 1 + Math.floor(next() * 70_000);
    parts.push(stream.subarray(at, at + size));
    at += size;
  }
  return parts;
}

/** The rows inflated, joined. */
async function inflated(parts: Uint8Array[], rowBytes: number): Promise<Uint8Array> {
  const rows: Uint8Array[] = [];
  await inflateRows(parts, rowBytes, (row) => void rows.push(row.slice()));
  const out = new Uint8Array(rows.length * rowBytes);
  rows.forEach((row, i) => out.set(row, i * rowBytes));
  return out;
}

describe.runIf(canInflate())('the WebAssembly inflater (inflate.wat)', () => {
  const settings: Array<[string, Parameters<typeof deflateRawSync>[1]]> = [
    ['stored blocks', { level: 0 }],
    ['level 1', { level: 1 }],
    ['level 4, as the converter', { level: 4 }],
    ['level 9', { level: 9 }],
    ['Huffman only', { level: 6, strategy: constants.Z_HUFFMAN_ONLY }],
    ['run lengths (distance 1)', { level: 6, strategy: constants.Z_RLE }],
    ['fixed codes', { level: 6, strategy: constants.Z_FIXED }],
  ];
  for (const [name, options] of settings)
    it(`gives zlib's bytes back, row by row, from ${name}, however the stream is cut`, async () => {
      const data = imageLike(8193 * 97, 11);
      const stream = deflateRawSync(data, options);
      for (const seed of [1, 2]) expect(Buffer.from(await inflated(split(stream, seed), 8193)).equals(Buffer.from(data))).toBe(true);
      expect(Buffer.from(await inflated([stream], 97)).equals(Buffer.from(data))).toBe(true);
    });

  it('inflates a stream larger than its buffers (a 4096² page of a 16-bit CT is 32 MB) with long codes among short ones', async () => {
    // Skewed symbol frequencies make codes longer than the 10-bit lookup.
    const next = random(5);
    const rowBytes = 8193;
    const data = new Uint8Array(rowBytes * 391).map(() => (next() < 0.97 ? 0 : Math.floor(next() ** 4 * 256)));
    const stream = deflateRawSync(data, { level: 4 });
    expect(Buffer.from(await inflated(split(stream, 3), rowBytes)).equals(Buffer.from(data))).toBe(true);
  });

  it('inflates two streams at once in one thread, each row waiting for the other stream, each to its own bytes', async () => {
    const rowBytes = 8193;
    const rowsOf = async (data: Uint8Array) => {
      const rows: Uint8Array[] = [];
      await inflateRows(split(deflateRawSync(data, { level: 4 }), 4), rowBytes, async (row) => {
        rows.push(row.slice());
        await new Promise((go) => setTimeout(go, 0));
      });
      return Buffer.concat(rows);
    };
    const a = imageLike(rowBytes * 60, 21);
    const b = imageLike(rowBytes * 45, 22);
    const [x, y] = await Promise.all([rowsOf(a), rowsOf(b)]);
    expect(x.equals(Buffer.from(a))).toBe(true);
    expect(y.equals(Buffer.from(b))).toBe(true);
  });

  it('refuses a stream cut short, one whose rows do not come out whole, and a block type 3', async () => {
    const data = imageLike(4000, 3);
    const stream = deflateRawSync(data, { level: 6 });
    await expect(inflated([stream.subarray(0, stream.length - 20)], 100)).rejects.toThrow(InflateError);
    await expect(inflated([stream], 3000)).rejects.toThrow(InflateError);
    // BFINAL 1, BTYPE 11.
    await expect(inflated([new Uint8Array([0b111, 0, 0, 0])], 1)).rejects.toThrow(InflateError);
  });

  it('refuses a match reaching before the stream began, and a stored block whose length is not its complement', async () => {
    // Fixed codes: the length-3 code (257) with distance code 0 (distance 1) as the very first symbol.
    // BFINAL 1, BTYPE 01, then 257 = 0000001 (7 bits), then distance 00000 (5 bits), end of block.
    const bits = [1, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
    const bytes = new Uint8Array(8);
    bits.forEach((b, i) => (bytes[i >> 3]! |= b << (i & 7)));
    await expect(inflated([bytes], 3)).rejects.toThrow(/damaged \(-5\)/);
    await expect(inflated([new Uint8Array([1, 4, 0, 4, 0, 1, 2, 3, 4])], 4)).rejects.toThrow(/damaged \(-2\)/);
    expect(await inflated([new Uint8Array([1, 4, 0, 0xfb, 0xff, 1, 2, 3, 4])], 4)).toEqual(new Uint8Array([1, 2, 3, 4]));
  });

  it('ends every damaged stream with its bytes or InflateError, never a hang or another error', async () => {
    const data = imageLike(50_000, 9);
    const stream = deflateRawSync(data, { level: 6 });
    const next = random(77);
    let refused = 0;
    for (let trial = 0; trial < 300; trial++) {
      // (A copy: a Buffer's slice is a view of the same bytes.)
      const bad = new Uint8Array(stream);
      for (let k = 0; k < 1 + Math.floor(next() * 4); k++) {
        const at = Math.floor(next() * bad.length);
        bad[at] = bad[at]! ^ (1 << Math.floor(next() * 8));
      }
      try {
        await inflated(split(bad, trial), 50);
      } catch (err) {
        expect(err).toBeInstanceOf(InflateError);
        refused++;
      }
    }
    expect(refused).toBeGreaterThan(100);
    // And a good stream after them all: nothing of theirs is left in the inflater.
    expect(Buffer.from(await inflated([stream], 50)).equals(Buffer.from(data))).toBe(true);
  });
});
