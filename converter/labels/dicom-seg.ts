/**
 * A DICOM Segmentation (PS3.3 A.51) read onto the grid of the study it was made on: its segments
 * (number, label, property type, recommended colour), and each frame placed on one of the study's
 * planes through its plane position, or through the source image it names. Binary frames are
 * bit-packed; fractional ones are thresholded at half their maximum; label-map frames hold segment
 * numbers. The result is a label map on the study's grid (values = segment numbers), handed on as
 * any label map is (segmentation.ts). Nothing of the SEG's header but the segment table goes on.
 */
import dicomParser from 'dicom-parser';
import type { CodecModules } from '../codecs/decode';
import { needsWasm, TRANSFER_SYNTAXES } from '../codecs/syntaxes';
import { InputError } from '../errors';
import { frameGroups, numbers, textOf, type DataSet, type V3 } from '../readers/dicom-geometry';
import { decodeFrame } from '../codecs/decode';
import { encapsulatedFrame, parseDicomBytes, pixelFormat, readFrame, syntaxOf } from '../readers/dicom-pixels';
import { isDicomOfClass } from '../readers/dicom-series';
import { SEG_SOP_CLASS, TAG } from '../readers/dicom-tags';
import type { Affine, Limits, Volume } from '../volume';
import type { ColourTable } from './colour-table';
import { dicomLabToRgb } from './colours';
import { invertAffine, throughAffine } from './grid';

const WHAT = 'the DICOM SEG';
const MAX_NAME = 120;
/** How far (in voxels) a frame's pixel centres may sit from the study's voxel centres. */
const ON_PLANE_VOXELS = 0.1;

/** Whether a file's first bytes are a DICOM SEG's (its meta group's SOP class). */
export const isDicomSeg = (head: Uint8Array): boolean => isDicomOfClass(head, SEG_SOP_CLASS);

/** Whether a SEG's frames need the WebAssembly codecs (JPEG 2000, JPEG-LS, ...): its meta group's transfer syntax says. */
export function segNeedsCodecs(head: Uint8Array): boolean {
  try {
    const uid = (dicomParser.readPart10Header(head).string(TAG.TransferSyntaxUID) ?? '').trim();
    return Object.hasOwn(TRANSFER_SYNTAXES, uid) && needsWasm(TRANSFER_SYNTAXES[uid]!.codec);
  } catch {
    return false;
  }
}

/** A SEG placed on a study: its label map (values = segment numbers), names and colours, notes. */
export interface SegOnStudy {
  volume: Volume;
  table: ColourTable;
  notes: string[];
}

/** The segment table (SegmentSequence): number → label (else the property type), colour, property type. */
function segmentsOf(ds: DataSet): ColourTable {
  const items = ds.elements[TAG.SegmentSequence]?.items ?? [];
  if (!items.length) throw new InputError(`${WHAT} describes no segment (it has no SegmentSequence)`);
  const table: ColourTable = new Map();
  for (const [k, { dataSet: item }] of items.entries()) {
    const number = item?.uint16(TAG.SegmentNumber);
    if (!item || !number) throw new InputError(`${WHAT}'s segment ${k + 1} has no SegmentNumber`);
    if (table.has(number)) throw new InputError(`${WHAT} describes segment ${number} twice`);
    const property = textOf(item.elements[TAG.SegmentedPropertyTypeCodeSequence]?.items?.[0]?.dataSet, TAG.CodeMeaning).slice(0, MAX_NAME);
    const name = (textOf(item, TAG.SegmentLabel) || property || `Segment ${number}`).slice(0, MAX_NAME);
    const lab = item.elements[TAG.RecommendedDisplayCIELabValue];
    const colour =
      lab && lab.length >= 6 ? dicomLabToRgb([0, 1, 2].map((i) => item.uint16(TAG.RecommendedDisplayCIELabValue, i)!)) : undefined;
    table.set(number, { name, ...(colour ? { colour } : {}), ...(property ? { property } : {}) });
  }
  return table;
}

type Kind = 'BINARY' | 'FRACTIONAL' | 'LABELMAP';

/**
 * Compressed binary frames. RLE (one segment of bytes) and Deflated Image Frame Compression hold
 * each frame's own packed bits (the first pixel a byte's lowest bit, the frame padded to a whole
 * byte). An image codec (JPEG lossless, JPEG-LS, JPEG 2000) holds a sample a pixel, 0 or 1: its
 * codestream states the frame's columns and rows, which the decoder checks, so a packed frame
 * there would be refused, not misread. Lossy JPEG is refused: a mask is not to be approximated.
 */
function packedFrames(
  ds: DataSet,
  pixel: dicomParser.Element,
  size: { rows: number; columns: number },
  frames: number,
  segment: (k: number) => number,
  codecs: CodecModules | null,
) {
  const syntax = syntaxOf(ds, WHAT);
  const { codec } = syntax;
  const lossy = () =>
    new InputError(`${WHAT}'s binary frames are compressed with ${syntax.name}, which loses pixels; a mask is read lossless only`);
  if (codec === 'native') throw new InputError(`${WHAT} has encapsulated pixel data under a native transfer syntax`);
  if (syntax.lossy === 'always') throw lossy();
  if (needsWasm(codec) && !codecs) throw new Error('the codecs were not loaded');
  // A packed frame decodes to its bytes of bits (a row of them); an image codec's to a byte a pixel.
  const bits = codec === 'rle' || codec === 'deflate';
  const format = bits
    ? { rows: 1, columns: Math.ceil((size.rows * size.columns) / 8), bitsAllocated: 8 as const, bitsStored: 8 }
    : { ...size, bitsAllocated: 8 as const, bitsStored: 8 };
  return (k: number) => {
    let decoded: { bytes: Uint8Array; lossy: boolean };
    try {
      decoded = decodeFrame(codec, encapsulatedFrame(ds, pixel, k, frames), format, codecs!);
    } catch (err) {
      throw new InputError(`${WHAT}'s frame ${k + 1} cannot be read (${(err as Error).message})`);
    }
    // The codestream must have kept every pixel (a reversible wavelet, no near-lossless error).
    if (decoded.lossy) throw lossy();
    const { bytes } = decoded;
    const value = segment(k);
    if (bits) return (p: number) => ((bytes[p >>> 3]! >> (p & 7)) & 1 ? value : 0);
    return (p: number) => (bytes[p] ? value : 0);
  };
}

/** How frame k's pixels say a segment is there: a function of the pixel index giving 0 (none) or a segment number. */
function framePixels(
  ds: DataSet,
  kind: Kind,
  rows: number,
  columns: number,
  frames: number,
  segment: (k: number) => number,
  codecs: CodecModules | null,
) {
  const pixel = ds.elements[TAG.PixelData];
  if (!pixel) throw new InputError(`${WHAT} has no pixel data`);
  const perFrame = rows * columns;
  if (kind === 'BINARY') {
    if ((ds.uint16(TAG.BitsAllocated) ?? 0) !== 1)
      throw new InputError(`a binary SEG has 1 bit allocated; ${WHAT} has ${ds.uint16(TAG.BitsAllocated)}`);
    if (pixel.encapsulatedPixelData) return packedFrames(ds, pixel, { rows, columns }, frames, segment, codecs);
    const need = Math.ceil((frames * perFrame) / 8);
    if (pixel.length < need || pixel.dataOffset + need > ds.byteArray.byteLength)
      throw new InputError(`${WHAT}'s pixel data is truncated: ${frames} frames of ${columns}×${rows} bits need ${need} bytes`);
    const bytes = ds.byteArray;
    const start = pixel.dataOffset;
    // Frames follow each other bit by bit (no padding between them); the first pixel is a byte's lowest bit.
    return (k: number) => {
      const base = k * perFrame;
      const value = segment(k);
      return (p: number) => {
        const bit = base + p;
        return (bytes[start + (bit >>> 3)]! >> (bit & 7)) & 1 ? value : 0;
      };
    };
  }
  const format = pixelFormat(ds, WHAT);
  if (needsWasm(format.syntax.codec) && !codecs) throw new Error('the codecs were not loaded');
  if (kind === 'FRACTIONAL') {
    if (format.bitsAllocated !== 8) throw new InputError(`a fractional SEG has 8 bits allocated; ${WHAT} has ${format.bitsAllocated}`);
    const max = ds.uint16(TAG.MaximumFractionalValue) ?? 255;
    if (!(max >= 1)) throw new InputError(`${WHAT}'s MaximumFractionalValue is ${max}`);
    return (k: number) => {
      const values = readFrame(ds, format, k, frames, WHAT, codecs).values;
      const value = segment(k);
      return (p: number) => (2 * values[p]! >= max ? value : 0);
    };
  }
  return (k: number) => {
    const values = readFrame(ds, format, k, frames, WHAT, codecs).values;
    return (p: number) => values[p]!;
  };
}

const toRas = (v: readonly number[]): V3 => [-v[0]!, -v[1]!, v[2]!];

/** A direction as a unit step along one voxel axis (±1), or null when it is not one. */
function axisStep(d: V3): { axis: number; sign: number } | null {
  const axis = [0, 1, 2].reduce((best, a) => (Math.abs(d[a]!) > Math.abs(d[best]!) ? a : best), 0);
  const off = d.map((v, a) => (a === axis ? Math.abs(Math.abs(v) - 1) : Math.abs(v)));
  return Math.max(...off) < 1e-3 ? { axis, sign: Math.sign(d[axis]!) } : null;
}

/** Where frame k's pixel (0, 0) lies on the study's grid, and the voxel steps of a column and a row. */
interface Placement {
  origin: V3;
  column: V3;
  row: V3;
}

/**
 * Frame k placed on the study's voxels: its pixels must be the study's voxels of one plane (the
 * same spacing and orientation, on a slice of the study), else the SEG is refused with the reason.
 */
function place(
  position: V3,
  iop: number[],
  spacing: [number, number],
  columns: number,
  rows: number,
  study: Pick<Volume, 'dims'> & { inverse: Affine },
  k: number,
): Placement {
  const { inverse } = study;
  const apply = (v: V3, w: number): V3 => throughAffine(inverse, v, w);
  const p = toRas(position);
  const origin = apply(p, 1);
  const column = apply(toRas(iop.slice(0, 3)).map((v) => v * spacing[1]) as V3, 0);
  const row = apply(toRas(iop.slice(3, 6)).map((v) => v * spacing[0]) as V3, 0);
  const cs = axisStep(column);
  const rs = axisStep(row);
  const corners = [origin, origin.map((v, a) => v + column[a]! * (columns - 1)), origin.map((v, a) => v + row[a]! * (rows - 1))];
  const off = Math.max(...corners.flatMap((c) => c.map((v) => Math.abs(v - Math.round(v)))));
  if (!cs || !rs || cs.axis === rs.axis || off > ON_PLANE_VOXELS) {
    throw new InputError(
      `${WHAT}'s frame ${k + 1} does not lie on the study's planes (its pixels are not the study's voxels: another pixel spacing, orientation or position); a SEG is placed on the slices of the study it was made on`,
    );
  }
  const axis = 3 - cs.axis - rs.axis;
  const slice = Math.round(origin[axis]!);
  if (slice < 0 || slice >= study.dims[axis]!)
    throw new InputError(
      `${WHAT}'s frame ${k + 1} lies outside the study (on its slice ${slice + 1} of ${study.dims[axis]} along that axis)`,
    );
  const unit = (s: { axis: number; sign: number }): V3 => [0, 1, 2].map((a) => (a === s.axis ? s.sign : 0)) as V3;
  return { origin: origin.map(Math.round) as V3, column: unit(cs), row: unit(rs) };
}

/** Frame k's position: its plane position, else that of the source image it names in the study. */
function framePosition(ds: DataSet, groups: ReturnType<typeof frameGroups>, k: number, study: Volume): V3 {
  const plane = groups.own(k, TAG.PlanePositionSequence);
  if (plane?.string(TAG.ImagePositionPatient)) return numbers(plane, TAG.ImagePositionPatient, 3, `${WHAT}'s frame ${k + 1}`) as V3;
  const source = groups.own(k, TAG.DerivationImageSequence)?.elements[TAG.SourceImageSequence]?.items?.[0]?.dataSet;
  const uid = textOf(source, TAG.ReferencedSOPInstanceUID);
  if (!uid) throw new InputError(`${WHAT}'s frame ${k + 1} states neither its plane position nor its source image`);
  if (!study.reference) throw new InputError(`${WHAT}'s frame ${k + 1} is placed by its source image, and the study is not a DICOM series`);
  const frame = source?.string(TAG.ReferencedFrameNumber)?.trim();
  const found = study.reference.positions.get(frame ? `${uid}#${frame}` : uid) ?? study.reference.positions.get(uid);
  if (!found) throw new InputError(`${WHAT}'s frame ${k + 1} names a source image that is not in the study`);
  return found;
}

/** The checks of the SEG's frames against the study: their count, and the frame of reference. */
function frameCount(ds: DataSet, groups: ReturnType<typeof frameGroups>, study: Volume, notes: string[]): number {
  const frames = ds.intString(TAG.NumberOfFrames) ?? 1;
  if (!(frames >= 1)) throw new InputError(`${WHAT} claims ${frames} frames`);
  if (groups.frames !== frames) throw new InputError(`${WHAT} has ${frames} frames, but its per-frame groups describe ${groups.frames}`);
  const own = textOf(ds, TAG.FrameOfReferenceUID);
  const studies = study.reference?.frameOfReference ?? '';
  if (own && studies && own !== studies)
    throw new InputError(`${WHAT}'s frame of reference is not the study's: it was made on another scan (give the study it was made on)`);
  const studyWord = study.reference ? "the study's series" : 'the study (not DICOM)';
  const whose = !own && !studies ? `neither ${studyWord} nor the SEG states a` : !own ? 'the SEG states no' : `${studyWord} states no`;
  if (!own || !studies) notes.push(`${whose} frame of reference: the SEG is placed by its frames' positions alone`);
  return frames;
}

/** A DICOM SEG file placed on `study` (canonical, full resolution): a label map of segment numbers. */
export function readDicomSeg(bytes: Uint8Array, study: Volume | null, limits: Limits, codecs: CodecModules | null = null): SegOnStudy {
  if (!study) throw new InputError(`${WHAT} is placed on the study it was made on: give that study too (--grid STUDY)`);
  const ds = parseDicomBytes(bytes, WHAT, limits.maxInflatedBytes);
  syntaxOf(ds, WHAT);
  const kind = textOf(ds, TAG.SegmentationType).toUpperCase();
  if (kind !== 'BINARY' && kind !== 'FRACTIONAL' && kind !== 'LABELMAP')
    throw new InputError(`${WHAT}'s SegmentationType is ${JSON.stringify(kind)}; BINARY, FRACTIONAL and LABELMAP are read`);
  const table = segmentsOf(ds);
  const notes: string[] = [];
  const groups = frameGroups(ds);
  const frames = frameCount(ds, groups, study, notes);
  const rows = ds.uint16(TAG.Rows) ?? 0;
  const columns = ds.uint16(TAG.Columns) ?? 0;
  if (rows < 1 || columns < 1) throw new InputError(`${WHAT} has ${rows} rows and ${columns} columns`);
  if (rows * columns * frames > limits.maxVoxels)
    throw new InputError(`${WHAT} claims ${frames} frames of ${columns}×${rows}, over the limit`);
  const segment = (k: number) => {
    if (kind === 'LABELMAP') return 0;
    const n = groups.own(k, TAG.SegmentIdentificationSequence)?.uint16(TAG.ReferencedSegmentNumber);
    if (!n) throw new InputError(`${WHAT}'s frame ${k + 1} names no segment (ReferencedSegmentNumber)`);
    if (!table.has(n)) throw new InputError(`${WHAT}'s frame ${k + 1} names segment ${n}, which the SEG does not describe`);
    return n;
  };
  const pixels = framePixels(ds, kind, rows, columns, frames, segment, codecs);
  const [nx, ny, nz] = study.dims;
  // Patient mm to the study's voxels, once for every frame.
  const grid = { dims: study.dims, inverse: invertAffine(study.affine) };
  const largest = Math.max(...table.keys());
  const data = largest <= 255 ? new Uint8Array(nx * ny * nz) : new Uint16Array(nx * ny * nz);
  let overlaps = 0;
  let outside = 0;
  let unknown = 0;
  for (let k = 0; k < frames; k++) {
    const where = `${WHAT}'s frame ${k + 1}`;
    const iop = numbers(groups.item(k, TAG.PlaneOrientationSequence) ?? ds, TAG.ImageOrientationPatient, 6, where);
    const spacing = numbers(groups.item(k, TAG.PixelMeasuresSequence) ?? ds, TAG.PixelSpacing, 2, where) as [number, number];
    const { origin, column, row } = place(framePosition(ds, groups, k, study), iop, spacing, columns, rows, grid, k);
    const at = pixels(k);
    for (let r = 0; r < rows; r++) {
      for (let c = 0; c < columns; c++) {
        const value = at(r * columns + c);
        if (!value) continue;
        if (!table.has(value)) {
          unknown++;
          continue;
        }
        const x = origin[0] + column[0] * c + row[0] * r;
        const y = origin[1] + column[1] * c + row[1] * r;
        const z = origin[2] + column[2] * c + row[2] * r;
        if (x < 0 || y < 0 || x >= nx || y >= ny || z < 0 || z >= nz) {
          outside++;
          continue;
        }
        const index = x + nx * (y + ny * z);
        const held = data[index]!;
        if (held && held !== value) {
          overlaps++;
          if (held < value) continue;
        }
        data[index] = value;
      }
    }
  }
  if (unknown) throw new InputError(`${WHAT}'s label-map frames hold values that name no segment it describes`);
  if (kind === 'FRACTIONAL')
    notes.push(
      `a fractional SEG (${textOf(ds, TAG.SegmentationFractionalType).toLowerCase() || 'probability'}): each segment holds the voxels of at least half its maximum value (${ds.uint16(TAG.MaximumFractionalValue) ?? 255})`,
    );
  if (overlaps) notes.push(`${overlaps} voxel(s) lie in more than one segment: each keeps the lowest segment number`);
  if (outside) notes.push(`${outside} segmented pixel(s) lie outside the study and were left out`);
  return {
    volume: { dims: study.dims, data, affine: study.affine, slope: 1, intercept: 0, unit: '', modality: 'SEG', notes: [] },
    table,
    notes,
  };
}
