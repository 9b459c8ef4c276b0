import { constants, createDeflate, gunzipSync, inflateSync } from 'node:zlib';
import type { Platform } from '../core';
import { inflateErrors, type Inflaters } from '../inflate';
import type { MakeDeflater } from '../png';
import { loadCodecs } from './codecs';

/** node:zlib's errors in the core's words (inflate.ts), so the CLI and the browser say the same. */
function zlibInflate(run: (bytes: Uint8Array, max: number) => Uint8Array, what: string) {
  return (bytes: Uint8Array, maxBytes: number): Uint8Array => {
    try {
      return run(bytes, maxBytes);
    } catch (err) {
      const e = err as NodeJS.ErrnoException;
      if (e.code === 'ERR_BUFFER_TOO_LARGE' || /maxOutputLength|Cannot create a Buffer larger/i.test(e.message)) throw inflateErrors.tooLarge(what, maxBytes);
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

/** node:zlib's deflater: deflates on the thread pool while the caller filters the next rows; waits once 4 MiB are queued. */
export const nodeDeflater: MakeDeflater = ({ level, memLevel, strategy }) => {
  const deflate = createDeflate({ level, memLevel, strategy: strategy === 'rle' ? constants.Z_RLE : constants.Z_DEFAULT_STRATEGY, chunkSize: 1 << 20 });
  const parts: Uint8Array[] = [];
  deflate.on('data', (data: Buffer) => parts.push(data));
  const done = new Promise<void>((resolve, reject) => {
    deflate.on('end', resolve);
    deflate.on('error', reject);
  });
  return {
    async write(bytes) {
      deflate.write(bytes);
      if (deflate.writableLength > 4 << 20) await new Promise((r) => deflate.once('drain', r));
    },
    async end() {
      deflate.end();
      await done;
      return parts;
    },
  };
};

/** The CLI's platform: node:zlib and the codecs loaded from node_modules. */
export const NODE_PLATFORM: Platform = { deflater: nodeDeflater, inflaters: NODE_INFLATERS, loadCodecs };
