import { constants, deflateRaw, gunzipSync, inflateSync } from 'node:zlib';
import type { Platform } from '../../../converter/core';
import { inflateErrors, type Inflaters } from '../../../converter/inflate';
import type { DeflateSegment } from '../../../converter/png';
import { loadCodecs } from './codecs';

/** node:zlib's errors in the core's words (inflate.ts), so the CLI and the browser say the same. */
function zlibInflate(run: (bytes: Uint8Array, max: number) => Uint8Array, what: string) {
  return (bytes: Uint8Array, maxBytes: number): Uint8Array => {
    try {
      return run(bytes, maxBytes);
    } catch (err) {
      const e = err as NodeJS.ErrnoException;
      if (e.code === 'ERR_BUFFER_TOO_LARGE' || /maxOutputLength|Cannot create a Buffer larger/i.test(e.message))
        throw inflateErrors.tooLarge(what, maxBytes);
      if (e.code === 'Z_BUF_ERROR' || /unexpected end/i.test(e.message)) throw inflateErrors.truncated(what);
      throw inflateErrors.corrupt(what);
    }
  };
}

/** node:zlib's inflaters: the same bytes as the core's, 2.5 to 3 times faster. */
export const NODE_INFLATERS: Inflaters = {
  gunzip: zlibInflate((b, max) => gunzipSync(b, { maxOutputLength: max }), 'gzip stream'),
  unzlib: zlibInflate((b, max) => inflateSync(b, { maxOutputLength: max }), 'compressed data'),
};

/** node:zlib's segment deflate: on the thread pool, so a page's segments deflate in parallel. */
export const nodeSegment: DeflateSegment = (bytes, { level, memLevel, strategy }, last) =>
  new Promise((resolve, reject) =>
    deflateRaw(
      bytes,
      {
        level,
        memLevel,
        strategy: strategy === 'rle' ? constants.Z_RLE : constants.Z_DEFAULT_STRATEGY,
        finishFlush: last ? constants.Z_FINISH : constants.Z_FULL_FLUSH,
      },
      (err, out) => (err ? reject(err) : resolve(out)),
    ),
  );

/** The CLI's platform: node:zlib and the codecs loaded from node_modules. */
export const NODE_PLATFORM: Platform = { deflate: nodeSegment, inflaters: NODE_INFLATERS, loadCodecs };
