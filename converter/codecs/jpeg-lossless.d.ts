// The subset of jpeg-lossless-decoder-js (2.1.2, which ships no declarations) the converter uses.
declare module 'jpeg-lossless-decoder-js' {
  export class Decoder {
    /** Decodes a JPEG lossless (process 14) codestream: samples of `numBytes` bytes, as Uint8Array or Uint16Array. */
    decode(buffer: ArrayBuffer, offset: number, length: number, numBytes: number): Uint8Array | Uint16Array;
  }
}
