/**
 * DICOM RLE lossless (PS3.5 Annex G): a 64-byte header of up to 15 segment offsets, each segment
 * one byte plane PackBits-encoded, most significant plane first. Written here (a page of code)
 * rather than taken from a package: the format is small and fixed, and a refusal of every malformed
 * frame, never a read past the end, matters more than speed.
 */
export class RleError extends Error {
  override name = 'RleError';
}

/** Decodes one frame of `pixels` samples of `bytesPerSample` bytes (1 sample per pixel) into little-endian bytes. */
export function decodeRle(frame: Uint8Array, pixels: number, bytesPerSample: number): Uint8Array {
  if (frame.byteLength < 64) throw new RleError('the RLE header is truncated');
  const view = new DataView(frame.buffer, frame.byteOffset, frame.byteLength);
  const segments = view.getUint32(0, true);
  if (segments !== bytesPerSample) throw new RleError(`the RLE frame has ${segments} segments where ${bytesPerSample} are needed`);
  const offsets = Array.from({ length: segments }, (_, i) => view.getUint32(4 + 4 * i, true));
  const out = new Uint8Array(pixels * bytesPerSample);
  for (let s = 0; s < segments; s++) {
    const start = offsets[s]!;
    const end = s + 1 < segments ? offsets[s + 1]! : frame.byteLength;
    if (start < 64 || end > frame.byteLength || end < start) throw new RleError(`RLE segment ${s + 1} lies outside the frame`);
    // Segment 0 holds the most significant byte: in little-endian output it goes last.
    const lane = bytesPerSample - 1 - s;
    let o = 0;
    let i = start;
    while (o < pixels && i < end) {
      const n = (frame[i++]! << 24) >> 24;
      if (n >= 0) {
        if (i + n + 1 > end || o + n + 1 > pixels) throw new RleError(`RLE segment ${s + 1} overruns its frame`);
        for (let k = 0; k <= n; k++) out[o++ * bytesPerSample + lane] = frame[i++]!;
      } else if (n !== -128) {
        if (i >= end || o - n + 1 > pixels) throw new RleError(`RLE segment ${s + 1} overruns its frame`);
        const value = frame[i++]!;
        for (let k = 0; k < 1 - n; k++) out[o++ * bytesPerSample + lane] = value;
      }
    }
    if (o < pixels) throw new RleError(`RLE segment ${s + 1} is truncated (${o} of ${pixels} pixels)`);
  }
  return out;
}
