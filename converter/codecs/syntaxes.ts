/**
 * The DICOM transfer syntaxes the converter reads, and how: byte order for native pixel data,
 * the codec for encapsulated frames, and whether the encoding can lose information. Anything not
 * listed here is refused with its UID.
 */
export type Codec = 'native' | 'rle' | 'deflate' | 'jpeg' | 'jpeg-lossless' | 'jpeg-ls' | 'j2k' | 'htj2k';

export interface TransferSyntax {
  name: string;
  codec: Codec;
  littleEndian: boolean;
  /** 'always': lossy by definition; 'maybe': the codestream says (irreversible wavelet, near-lossless); 'never': lossless. */
  lossy: 'never' | 'maybe' | 'always';
  /** The dataset after the file meta group is deflated (PS3.5 A.5). */
  deflated?: boolean;
}

export const TRANSFER_SYNTAXES: Record<string, TransferSyntax> = {
  '1.2.840.10008.1.2': { name: 'implicit VR little endian', codec: 'native', littleEndian: true, lossy: 'never' },
  '1.2.840.10008.1.2.1': { name: 'explicit VR little endian', codec: 'native', littleEndian: true, lossy: 'never' },
  '1.2.840.10008.1.2.2': { name: 'explicit VR big endian', codec: 'native', littleEndian: false, lossy: 'never' },
  '1.2.840.10008.1.2.1.99': {
    name: 'deflated explicit VR little endian',
    codec: 'native',
    littleEndian: true,
    lossy: 'never',
    deflated: true,
  },
  '1.2.840.10008.1.2.5': { name: 'RLE lossless', codec: 'rle', littleEndian: true, lossy: 'never' },
  // Each frame's native bytes deflated on their own (PS3.5 A.4.11), as binary SEGs are written.
  '1.2.840.10008.1.2.8.1': { name: 'Deflated Image Frame Compression', codec: 'deflate', littleEndian: true, lossy: 'never' },
  '1.2.840.10008.1.2.4.50': { name: 'JPEG baseline (process 1)', codec: 'jpeg', littleEndian: true, lossy: 'always' },
  '1.2.840.10008.1.2.4.51': { name: 'JPEG extended (processes 2 and 4)', codec: 'jpeg', littleEndian: true, lossy: 'always' },
  '1.2.840.10008.1.2.4.57': { name: 'JPEG lossless (process 14)', codec: 'jpeg-lossless', littleEndian: true, lossy: 'never' },
  '1.2.840.10008.1.2.4.70': {
    name: 'JPEG lossless (process 14, selection value 1)',
    codec: 'jpeg-lossless',
    littleEndian: true,
    lossy: 'never',
  },
  '1.2.840.10008.1.2.4.80': { name: 'JPEG-LS lossless', codec: 'jpeg-ls', littleEndian: true, lossy: 'never' },
  '1.2.840.10008.1.2.4.81': { name: 'JPEG-LS near-lossless', codec: 'jpeg-ls', littleEndian: true, lossy: 'maybe' },
  '1.2.840.10008.1.2.4.90': { name: 'JPEG 2000 lossless', codec: 'j2k', littleEndian: true, lossy: 'never' },
  '1.2.840.10008.1.2.4.91': { name: 'JPEG 2000', codec: 'j2k', littleEndian: true, lossy: 'maybe' },
  '1.2.840.10008.1.2.4.201': { name: 'High-Throughput JPEG 2000 lossless', codec: 'htj2k', littleEndian: true, lossy: 'never' },
  '1.2.840.10008.1.2.4.202': { name: 'High-Throughput JPEG 2000 (RPCL) lossless', codec: 'htj2k', littleEndian: true, lossy: 'never' },
  '1.2.840.10008.1.2.4.203': { name: 'High-Throughput JPEG 2000', codec: 'htj2k', littleEndian: true, lossy: 'maybe' },
};

/** The syntax of a UID, or a refusal that names it. */
export function transferSyntax(uid: string, what: string, refuse: (message: string) => Error): TransferSyntax {
  const syntax = Object.hasOwn(TRANSFER_SYNTAXES, uid) ? TRANSFER_SYNTAXES[uid] : undefined;
  if (!syntax)
    throw refuse(
      `${what} uses transfer syntax ${uid}, which this converter does not read (it reads ${Object.values(TRANSFER_SYNTAXES)
        .map((s) => s.name)
        .join(', ')})`,
    );
  return syntax;
}

/** Whether a codec is one of the WebAssembly builds (loaded only for files that need them). */
export const needsWasm = (codec: Codec): boolean => codec === 'jpeg' || codec === 'jpeg-ls' || codec === 'j2k' || codec === 'htj2k';
