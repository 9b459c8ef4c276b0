import { closeSync, openSync, readFileSync, readSync, statSync } from 'node:fs';
import { basename, dirname, isAbsolute, join, relative, resolve } from 'node:path';
import { inflateSync } from 'node:zlib';
import { InputError } from './errors';
import { gunzipCapped } from './gzip';
import type { Limits } from './volume';

/** Reads a file after checking its size against the limits. */
export function readBounded(path: string, limits: Limits): Uint8Array {
  let size: number;
  try {
    size = statSync(path).size;
  } catch {
    throw new InputError(`${basename(path)} does not exist or cannot be read`);
  }
  if (size > limits.maxInflatedBytes) throw new InputError(`${basename(path)} is ${size} bytes, over the limit of ${limits.maxInflatedBytes}`);
  return readFileSync(path);
}

/** Reads `length` bytes at `position` of a file. */
export function readRange(path: string, position: number, length: number): Uint8Array {
  const out = new Uint8Array(length);
  const fd = openSync(path, 'r');
  try {
    let done = 0;
    while (done < length) {
      const n = readSync(fd, out, done, length - done, position + done);
      if (n === 0) throw new InputError(`${path} ended early`);
      done += n;
    }
  } finally {
    closeSync(fd);
  }
  return out;
}

/**
 * Resolves a detached data file named in a header, refusing names that climb out of the header's
 * folder (a header must not make the converter read arbitrary files).
 */
export function siblingFile(headerPath: string, name: string): string {
  const folder = dirname(resolve(headerPath));
  const path = resolve(folder, name);
  const rel = relative(folder, path);
  if (isAbsolute(name) || rel.startsWith('..') || rel === '') throw new InputError(`the header names a data file outside its folder: ${name}`);
  return join(folder, rel);
}

/** Inflates a zlib (RFC 1950) stream with the same cap and errors as gunzipCapped. */
export function inflateCapped(bytes: Uint8Array, maxBytes: number): Uint8Array {
  try {
    return inflateSync(bytes, { maxOutputLength: maxBytes });
  } catch (err) {
    const e = err as NodeJS.ErrnoException;
    if (e.code === 'ERR_BUFFER_TOO_LARGE') throw new InputError(`the compressed data inflates to more than ${maxBytes} bytes (the limit)`);
    if (e.code === 'Z_BUF_ERROR') throw new InputError('the compressed data is truncated');
    throw new InputError('the compressed data is corrupt');
  }
}

/**
 * The voxel payload of a text-header format: after the header in the same file, or in a detached
 * file beside it; raw, gzip or zlib compressed.
 */
export function payload(options: {
  bytes: Uint8Array;
  headerEnd: number;
  headerPath: string;
  dataFile?: string;
  compression: 'none' | 'gzip' | 'zlib';
  limits: Limits;
}): Uint8Array {
  const { limits } = options;
  const data = options.dataFile ? readBounded(siblingFile(options.headerPath, options.dataFile), limits) : options.bytes.subarray(options.headerEnd);
  if (options.compression === 'gzip') return gunzipCapped(data, limits.maxInflatedBytes);
  if (options.compression === 'zlib') return inflateCapped(data, limits.maxInflatedBytes);
  return data;
}
