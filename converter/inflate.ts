/**
 * Capped inflation of gzip (RFC 1952), zlib (RFC 1950) and raw DEFLATE streams, for the readers:
 * a small file must not inflate to gigabytes, so output stops at the cap before the memory is spent.
 *
 * The core's own inflaters are fflate's streaming ones (pure JavaScript: they run in the browser's
 * converter worker); the CLI hands in node:zlib's (node/platform.ts), which inflate the samples
 * 2.5 to 3 times faster. Both give the same bytes and the same errors (tests run the same damaged
 * streams through both), and both check the trailer: gzip's CRC-32 and length, zlib's Adler-32.
 */
import { Inflate } from 'fflate';
import { concat } from './bytes';
import { adler32, crc32 } from './checksums';
import { InputError } from './errors';

export interface Inflaters {
  /** A gzip stream, inflated to at most `maxBytes`. */
  gunzip(bytes: Uint8Array, maxBytes: number): Uint8Array;
  /** A zlib stream (MetaImage's CompressedData), inflated to at most `maxBytes`. */
  unzlib(bytes: Uint8Array, maxBytes: number): Uint8Array;
}

/** The errors every inflater gives, by kind of stream ("gzip stream", "compressed data"). */
export const inflateErrors = {
  tooLarge: (what: string, max: number) => new InputError(`the ${what} inflates to more than ${max} bytes (the limit)`),
  truncated: (what: string) => new InputError(`the ${what} is truncated`),
  corrupt: (what: string) => new InputError(`the ${what} is corrupt`),
};

/** True when the bytes start with the gzip magic. */
export function isGzip(bytes: Uint8Array): boolean {
  return bytes.byteLength >= 2 && bytes[0] === 0x1f && bytes[1] === 0x8b;
}

/** Raw DEFLATE inflated in 64 KiB steps, stopping at the cap; `errors` says what went wrong in the caller's words. */
export function inflateRawCapped(
  deflated: Uint8Array,
  maxBytes: number,
  errors: { tooLarge(): Error; truncated(): Error; corrupt(): Error },
): Uint8Array {
  const parts: Uint8Array[] = [];
  let total = 0;
  let ended = false;
  const stream = new Inflate((chunk, final) => {
    total += chunk.length;
    if (total > maxBytes) throw errors.tooLarge();
    parts.push(chunk);
    if (final) ended = true;
  });
  try {
    for (let o = 0; o < deflated.length; o += 65536) stream.push(deflated.subarray(o, o + 65536), o + 65536 >= deflated.length);
    if (deflated.length === 0) stream.push(new Uint8Array(0), true);
  } catch (err) {
    if (err instanceof InputError) throw err;
    // fflate says "unexpected EOF" for a stream cut short, anything else for damage.
    if (/unexpected EOF/i.test((err as Error).message)) throw errors.truncated();
    throw errors.corrupt();
  }
  if (!ended) throw errors.truncated();
  return concat(parts);
}

/** The length of a gzip member's header (RFC 1952 2.3), or -1 when it is cut short. */
function gzipHeaderLength(b: Uint8Array): number {
  if (b.length < 10) return -1;
  const flags = b[3]!;
  let p = 10;
  if (flags & 4) {
    if (p + 2 > b.length) return -1;
    p += 2 + (b[p]! | (b[p + 1]! << 8));
  }
  for (const bit of [8, 16]) {
    if (flags & bit) {
      while (p < b.length && b[p] !== 0) p++;
      p++;
    }
  }
  if (flags & 2) p += 2;
  return p <= b.length ? p : -1;
}

const u32le = (b: Uint8Array, p: number) => (b[p]! | (b[p + 1]! << 8) | (b[p + 2]! << 16) | (b[p + 3]! << 24)) >>> 0;
const u32be = (b: Uint8Array, p: number) => ((b[p]! << 24) | (b[p + 1]! << 16) | (b[p + 2]! << 8) | b[p + 3]!) >>> 0;

/** The errors of inflateRawCapped for one kind of stream. */
function withErrors(what: string, max: number) {
  return {
    tooLarge: () => inflateErrors.tooLarge(what, max),
    truncated: () => inflateErrors.truncated(what),
    corrupt: () => inflateErrors.corrupt(what),
  };
}

/** The core's inflaters (fflate, with the trailers checked here). */
export const JS_INFLATERS: Inflaters = {
  gunzip(bytes, maxBytes) {
    const what = 'gzip stream';
    if (!isGzip(bytes)) throw inflateErrors.corrupt(what);
    const start = gzipHeaderLength(bytes);
    if (start < 0 || bytes.length < start + 8) throw inflateErrors.truncated(what);
    if (bytes[2] !== 8) throw inflateErrors.corrupt(what);
    const out = inflateRawCapped(bytes.subarray(start, bytes.length - 8), maxBytes, withErrors(what, maxBytes));
    // A single member ends with its CRC-32 and length modulo 2³²: both must match what was inflated.
    const trailer = bytes.length - 8;
    if (u32le(bytes, trailer) !== crc32(out) || u32le(bytes, trailer + 4) !== out.length % 2 ** 32) throw inflateErrors.corrupt(what);
    return out;
  },
  unzlib(bytes, maxBytes) {
    const what = 'compressed data';
    if (bytes.length < 2) throw inflateErrors.truncated(what);
    if ((bytes[0]! & 0x0f) !== 8 || ((bytes[0]! << 8) | bytes[1]!) % 31 !== 0 || bytes[1]! & 0x20) throw inflateErrors.corrupt(what);
    if (bytes.length < 6) throw inflateErrors.truncated(what);
    const out = inflateRawCapped(bytes.subarray(2, bytes.length - 4), maxBytes, withErrors(what, maxBytes));
    if (u32be(bytes, bytes.length - 4) !== adler32(out)) throw inflateErrors.corrupt(what);
    return out;
  },
};
