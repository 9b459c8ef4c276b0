import { gunzipSync } from 'node:zlib';
import { InputError } from './errors';

/** True when the bytes start with the gzip magic. */
export function isGzip(bytes: Uint8Array): boolean {
  return bytes.byteLength >= 2 && bytes[0] === 0x1f && bytes[1] === 0x8b;
}

/**
 * Inflates a gzip stream, refusing to produce more than `maxBytes` (decompression bombs stop at the
 * cap, before the memory is spent). A truncated stream or a bad CRC is an InputError.
 */
export function gunzipCapped(bytes: Uint8Array, maxBytes: number): Uint8Array {
  try {
    return gunzipSync(bytes, { maxOutputLength: maxBytes });
  } catch (err) {
    const e = err as NodeJS.ErrnoException;
    if (e.code === 'ERR_BUFFER_TOO_LARGE' || /maxOutputLength|Cannot create a Buffer larger/i.test(e.message)) {
      throw new InputError(`the gzip stream inflates to more than ${maxBytes} bytes (the limit)`);
    }
    if (e.code === 'Z_BUF_ERROR' || /unexpected end/i.test(e.message)) throw new InputError('the gzip stream is truncated');
    if (e.code === 'Z_DATA_ERROR') throw new InputError(`the gzip stream is corrupt (${e.message.replace(/^.*?: /, '')})`);
    throw new InputError('the gzip stream cannot be read');
  }
}
