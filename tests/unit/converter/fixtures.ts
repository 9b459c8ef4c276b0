// Input files made by code for the converter's tests: NIfTI-1/2, DICOM (explicit VR little endian),
// MetaImage and NRRD. Each writer takes the voxels (x fastest) and the geometry to state.
import { gzipSync } from 'node:zlib';
import { concat } from '../../../converter/bytes';

export { niftiBytes, type NiftiSpec } from '../../../scripts/lib/nifti-writer';

export const gz = (bytes: Uint8Array) => new Uint8Array(gzipSync(bytes));

type Element = { tag: number; vr: string; value: Uint8Array };

function text(value: string): Uint8Array {
  const bytes = new TextEncoder().encode(value);
  return bytes.length % 2 ? Uint8Array.from([...bytes, 0x20]) : bytes;
}
function u16(value: number): Uint8Array {
  const b = new Uint8Array(2);
  new DataView(b.buffer).setUint16(0, value, true);
  return b;
}
function uid(value: string): Uint8Array {
  const bytes = new TextEncoder().encode(value);
  return bytes.length % 2 ? Uint8Array.from([...bytes, 0]) : bytes;
}

function encodeElements(elements: Element[]): Uint8Array {
  const parts: Uint8Array[] = [];
  for (const { tag, vr, value } of elements.sort((a, b) => a.tag - b.tag)) {
    const long = ['OB', 'OW', 'SQ', 'UN', 'UT'].includes(vr);
    const head = new Uint8Array(long ? 12 : 8);
    const view = new DataView(head.buffer);
    view.setUint16(0, tag >>> 16, true);
    view.setUint16(2, tag & 0xffff, true);
    head[4] = vr.charCodeAt(0);
    head[5] = vr.charCodeAt(1);
    if (long) view.setUint32(8, value.length, true);
    else view.setUint16(6, value.length, true);
    parts.push(head, value);
  }
  return concat(parts);
}

export interface DicomSpec {
  rows: number;
  columns: number;
  pixels: Int16Array | Uint16Array | Uint8Array;
  position: number[];
  /** ImageOrientationPatient (null: none). */
  orientation?: number[] | null;
  /** The dataset's SOP class UID (none unless given). */
  sopClass?: string;
  /** SOP instance UID, EchoNumbers and TemporalPositionIdentifier (none unless given). */
  instance?: string;
  echo?: number;
  phase?: number;
  spacing?: [number, number];
  slope?: number;
  intercept?: number;
  modality?: string;
  patientName?: string;
  patientId?: string;
  seriesUid?: string;
  seriesDescription?: string;
  transferSyntax?: string;
  frames?: number;
  /** Per-frame positions for an enhanced multi-frame file. */
  framePositions?: number[][];
  omitPixels?: boolean;
  pixelLengthDelta?: number;
  /** Bits stored below the 8 or 16 allocated (the pixels' own bits above are left as given). */
  bitsStored?: number;
  photometric?: 'MONOCHROME1' | 'MONOCHROME2' | 'RGB';
  samplesPerPixel?: number;
  paddingValue?: number;
  /** Encapsulated pixel data: these frames' codestreams, one fragment each, after an empty offset table (instead of `pixels`). */
  encapsulated?: Uint8Array[];
  /** Per-frame rescale (slope, intercept), in the per-frame functional groups (with framePositions). */
  frameRescales?: Array<[number, number]>;
}

/** A DICOM Part 10 file in explicit VR little endian (or another transfer syntax UID, unencoded). */
export function dicomBytes(spec: DicomSpec): Uint8Array {
  const syntax = spec.transferSyntax ?? '1.2.840.10008.1.2.1';
  const bits = spec.pixels instanceof Uint8Array ? 8 : 16;
  const stored = spec.bitsStored ?? bits;
  const signed = spec.pixels instanceof Int16Array;
  const meta = encodeElements([
    { tag: 0x00020001, vr: 'OB', value: Uint8Array.from([0, 1]) },
    { tag: 0x00020002, vr: 'UI', value: uid('1.2.840.10008.5.1.4.1.1.4') },
    { tag: 0x00020003, vr: 'UI', value: uid('1.2.3.4.5.6.7') },
    { tag: 0x00020010, vr: 'UI', value: uid(syntax) },
  ]);
  const groupLength = encodeElements([
    { tag: 0x00020000, vr: 'UL', value: Uint8Array.from([meta.length & 0xff, (meta.length >> 8) & 0xff, 0, 0]) },
  ]);
  const pixelBytes = new Uint8Array(spec.pixels.buffer, spec.pixels.byteOffset, spec.pixels.byteLength);
  const delta = spec.pixelLengthDelta ?? 0;
  const elements: Element[] = [
    ...(spec.sopClass ? [{ tag: 0x00080016, vr: 'UI', value: uid(spec.sopClass) }] : []),
    ...(spec.instance ? [{ tag: 0x00080018, vr: 'UI', value: uid(spec.instance) }] : []),
    { tag: 0x00080060, vr: 'CS', value: text(spec.modality ?? 'MR') },
    ...(spec.echo !== undefined ? [{ tag: 0x00180086, vr: 'IS', value: text(String(spec.echo)) }] : []),
    { tag: 0x00100010, vr: 'PN', value: text(spec.patientName ?? 'DOE^JANE') },
    { tag: 0x00100020, vr: 'LO', value: text(spec.patientId ?? 'PID-123456') },
    { tag: 0x0020000e, vr: 'UI', value: uid(spec.seriesUid ?? '1.2.3.4.5') },
    ...(spec.seriesDescription ? [{ tag: 0x0008103e, vr: 'LO', value: text(spec.seriesDescription) }] : []),
    { tag: 0x00200032, vr: 'DS', value: text(spec.position.join('\\')) },
    ...(spec.orientation === null ? [] : [{ tag: 0x00200037, vr: 'DS', value: text((spec.orientation ?? [1, 0, 0, 0, 1, 0]).join('\\')) }]),
    ...(spec.phase !== undefined ? [{ tag: 0x00200100, vr: 'IS', value: text(String(spec.phase)) }] : []),
    { tag: 0x00280002, vr: 'US', value: u16(spec.samplesPerPixel ?? 1) },
    { tag: 0x00280004, vr: 'CS', value: text(spec.photometric ?? 'MONOCHROME2') },
    { tag: 0x00280010, vr: 'US', value: u16(spec.rows) },
    { tag: 0x00280011, vr: 'US', value: u16(spec.columns) },
    { tag: 0x00280030, vr: 'DS', value: text((spec.spacing ?? [1, 1]).join('\\')) },
    { tag: 0x00280100, vr: 'US', value: u16(bits) },
    { tag: 0x00280101, vr: 'US', value: u16(stored) },
    { tag: 0x00280102, vr: 'US', value: u16(stored - 1) },
    { tag: 0x00280103, vr: 'US', value: u16(signed ? 1 : 0) },
    ...(spec.paddingValue !== undefined ? [{ tag: 0x00280120, vr: signed ? 'SS' : 'US', value: u16(spec.paddingValue & 0xffff) }] : []),
    { tag: 0x00281052, vr: 'DS', value: text(String(spec.intercept ?? 0)) },
    { tag: 0x00281053, vr: 'DS', value: text(String(spec.slope ?? 1)) },
  ];
  if (spec.frames) elements.push({ tag: 0x00280008, vr: 'IS', value: text(String(spec.frames)) });
  if (spec.framePositions) {
    const items = spec.framePositions.map((p, k) => {
      const position = encodeElements([{ tag: 0x00200032, vr: 'DS', value: text(p.join('\\')) }]);
      const inner = sequence(0x00209113, [position]);
      const rescale = spec.frameRescales?.[k];
      if (!rescale) return inner;
      const values = encodeElements([
        { tag: 0x00281052, vr: 'DS', value: text(String(rescale[1])) },
        { tag: 0x00281053, vr: 'DS', value: text(String(rescale[0])) },
      ]);
      return concat([inner, sequence(0x00289145, [values])]);
    });
    elements.push({ tag: 0x52009230, vr: 'SQ', value: items.length ? sequenceBody(items) : new Uint8Array() });
  }
  if (spec.encapsulated)
    return concat([
      new Uint8Array(128),
      new TextEncoder().encode('DICM'),
      groupLength,
      meta,
      encodeElements(elements),
      encapsulatedPixels(spec.encapsulated),
    ]);
  if (!spec.omitPixels) {
    const value = delta < 0 ? pixelBytes.subarray(0, pixelBytes.length + delta) : concat([pixelBytes, new Uint8Array(delta)]);
    elements.push({ tag: 0x7fe00010, vr: 'OW', value });
  }
  return concat([new Uint8Array(128), new TextEncoder().encode('DICM'), groupLength, meta, encodeElements(elements)]);
}

/** Pixel data of undefined length: an empty basic offset table, one item per fragment (padded to even), the delimiter. */
function encapsulatedPixels(fragments: Uint8Array[]): Uint8Array {
  const head = new Uint8Array(12);
  const view = new DataView(head.buffer);
  view.setUint16(0, 0x7fe0, true);
  view.setUint16(2, 0x0010, true);
  head[4] = 0x4f; // O
  head[5] = 0x42; // B
  view.setUint32(8, 0xffffffff, true);
  const even = (f: Uint8Array) => (f.length % 2 ? concat([f, new Uint8Array(1)]) : f);
  const delimiter = new Uint8Array(8);
  new DataView(delimiter.buffer).setUint16(0, 0xfffe, true);
  new DataView(delimiter.buffer).setUint16(2, 0xe0dd, true);
  return concat([head, item(new Uint8Array()), ...fragments.map((f) => item(even(f))), delimiter]);
}

function item(body: Uint8Array): Uint8Array {
  const head = new Uint8Array(8);
  const view = new DataView(head.buffer);
  view.setUint16(0, 0xfffe, true);
  view.setUint16(2, 0xe000, true);
  view.setUint32(4, body.length, true);
  return concat([head, body]);
}
function sequenceBody(items: Uint8Array[]): Uint8Array {
  return concat(items.map(item));
}
function sequence(tag: number, items: Uint8Array[]): Uint8Array {
  return encodeElements([{ tag, vr: 'SQ', value: sequenceBody(items) }]);
}

/** A MetaImage (.mha) file with the data inline, optionally zlib-compressed. */
export function mhaBytes(header: Record<string, string>, data: Uint8Array): Uint8Array {
  const lines = Object.entries(header).map(([k, v]) => `${k} = ${v}`);
  return concat([new TextEncoder().encode(`${lines.join('\n')}\nElementDataFile = LOCAL\n`), data]);
}

/** An NRRD file with the data attached, and the header's key/value pairs (`key:=value`) after its fields. */
export function nrrdBytes(header: Record<string, string>, data: Uint8Array, keys: Record<string, string> = {}): Uint8Array {
  const lines = [...Object.entries(header).map(([k, v]) => `${k}: ${v}`), ...Object.entries(keys).map(([k, v]) => `${k}:=${v}`)];
  return concat([new TextEncoder().encode(`NRRD0004\n${lines.join('\n')}\n\n`), data]);
}

export const bytesOf = (view: ArrayBufferView) => new Uint8Array(view.buffer, view.byteOffset, view.byteLength);
