import { InputError } from './errors';
import type { Inflaters } from './inflate';
import { readWhole, siblingFile, type InputSource, type SourceFile } from './source';
import type { Limits } from './volume';

/**
 * The voxel payload of a text-header format: after the header in the same file, or in a detached
 * file beside it; raw, gzip or zlib compressed.
 */
export function payload(options: {
  bytes: Uint8Array;
  headerEnd: number;
  source: InputSource;
  header: SourceFile;
  dataFile?: string;
  compression: 'none' | 'gzip' | 'zlib';
  limits: Limits;
  inflaters: Inflaters;
  /** Lines of text before the data (NRRD's line skip), passed over before any decompression. */
  lineSkip?: number;
  /** Bytes before the data (MetaImage's HeaderSize), passed over before any decompression. */
  skipBytes?: number;
  /** The data are the last this many bytes, whatever comes before (NRRD's byte skip -1, MetaImage's HeaderSize -1). */
  last?: number;
}): Uint8Array {
  const { limits, inflaters } = options;
  let data = options.dataFile
    ? readWhole(siblingFile(options.source, options.header, options.dataFile), limits)
    : options.bytes.subarray(options.headerEnd);
  for (let line = 0; line < (options.lineSkip ?? 0); line++) {
    const end = data.indexOf(0x0a);
    if (end < 0) throw new InputError(`the data ends before its ${options.lineSkip} skipped lines`);
    data = data.subarray(end + 1);
  }
  if (options.skipBytes) {
    if (options.skipBytes > data.byteLength)
      throw new InputError(`the data file is ${data.byteLength} bytes, shorter than the ${options.skipBytes} it skips`);
    data = data.subarray(options.skipBytes);
  }
  if (options.compression === 'gzip') data = inflaters.gunzip(data, limits.maxInflatedBytes);
  else if (options.compression === 'zlib') data = inflaters.unzlib(data, limits.maxInflatedBytes);
  if (options.last === undefined) return data;
  if (data.byteLength < options.last)
    throw new InputError(`the data are ${data.byteLength} bytes, fewer than the ${options.last} the header's sizes need`);
  return data.subarray(data.byteLength - options.last);
}
