// DICOM studies and DICOM SEGs made by dcmjs for the SEG reader's tests: a CT series of axial
// slices (LPS, as scanners write them) and segmentations of it, binary (bit-packed across frames),
// fractional or label-map, placed by plane positions or by the source images they name.
import { spawnSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import dcmjs from 'dcmjs';
import { fromRoot } from '../../../scripts/lib/paths';

export const CT_IMAGE = '1.2.840.10008.5.1.4.1.1.2';
export const SEG_STORAGE = '1.2.840.10008.5.1.4.1.1.66.4';
const EXPLICIT_LE = '1.2.840.10008.1.2.1';

export interface StudySpec {
  columns: number;
  rows: number;
  slices: number;
  /** The first slice's ImagePositionPatient (LPS mm). */
  origin: [number, number, number];
  /** PixelSpacing: between rows, between columns. */
  spacing: [number, number];
  /** Between slices, along the normal (+S). */
  gap: number;
  frameOfReference: string;
  seriesUid: string;
}

/** A small axial study (6 × 5 × 4, 0.8 × 0.6 mm pixels 2 mm apart, at (10, 20, 30) mm), with `over` changed. */
export const studySpec = (over: Partial<StudySpec> = {}): StudySpec => ({
  columns: 6,
  rows: 5,
  slices: 4,
  origin: [10, 20, 30],
  spacing: [0.8, 0.6],
  gap: 2,
  frameOfReference: '1.2.826.0.1.99.2',
  seriesUid: '1.2.826.0.1.99.3',
  ...over,
});

export const sopUid = (spec: StudySpec, z: number) => `${spec.seriesUid}.${z + 1}`;
export const slicePosition = (spec: StudySpec, z: number): number[] => [spec.origin[0], spec.origin[1], spec.origin[2] + spec.gap * z];

const meta = (sopClass: string, instance: string, syntax = EXPLICIT_LE) => ({
  FileMetaInformationVersion: { Value: [Uint8Array.from([0, 1]).buffer], vr: 'OB' },
  MediaStorageSOPClassUID: { Value: [sopClass], vr: 'UI' },
  MediaStorageSOPInstanceUID: { Value: [instance], vr: 'UI' },
  TransferSyntaxUID: { Value: [syntax], vr: 'UI' },
});

/** Signed 16-bit grey pixels, as a CT stores them. */
const CT_PIXELS = {
  SamplesPerPixel: 1,
  PhotometricInterpretation: 'MONOCHROME2',
  BitsAllocated: 16,
  BitsStored: 16,
  HighBit: 15,
  PixelRepresentation: 1,
};

const patient = { PatientName: 'DOE^JANE', PatientID: 'PID-SEG-4711', StudyInstanceUID: '1.2.826.0.1.99.1', StudyDate: '20240229' };

/** The study's slices (value of pixel (c, r) of slice z: 100 z + 10 r + c, int16 HU), one file each. */
export function studySlices(spec: StudySpec): Array<{ name: string; bytes: Uint8Array }> {
  return Array.from({ length: spec.slices }, (_, z) => {
    const pixels = Int16Array.from(
      { length: spec.rows * spec.columns },
      (_, p) => 100 * z + 10 * Math.floor(p / spec.columns) + (p % spec.columns),
    );
    const dataset = {
      _meta: meta(CT_IMAGE, sopUid(spec, z)),
      _vrMap: { PixelData: 'OW' },
      ...patient,
      SOPClassUID: CT_IMAGE,
      SOPInstanceUID: sopUid(spec, z),
      SeriesInstanceUID: spec.seriesUid,
      FrameOfReferenceUID: spec.frameOfReference,
      Modality: 'CT',
      ImagePositionPatient: slicePosition(spec, z),
      ImageOrientationPatient: [1, 0, 0, 0, 1, 0],
      PixelSpacing: spec.spacing,
      SliceThickness: spec.gap,
      Rows: spec.rows,
      Columns: spec.columns,
      ...CT_PIXELS,
      RescaleIntercept: 0,
      RescaleSlope: 1,
      PixelData: [pixels.buffer],
    };
    return { name: `slice-${String(z).padStart(3, '0')}.dcm`, bytes: new Uint8Array(dcmjs.data.datasetToBuffer(dataset)) };
  });
}

/** The study's slices written into `dir` (made if missing), with `extra` files beside them; `dir`. */
export function writeStudy(dir: string, spec: StudySpec, extra: Record<string, Uint8Array> = {}): string {
  mkdirSync(dir, { recursive: true });
  for (const { name, bytes } of studySlices(spec)) writeFileSync(join(dir, name), bytes);
  for (const [name, bytes] of Object.entries(extra)) writeFileSync(join(dir, name), bytes);
  return dir;
}

export const ENHANCED_CT_IMAGE = '1.2.840.10008.5.1.4.1.1.2.1';

/** The same study as one enhanced multi-frame file (per-frame plane positions, shared orientation and spacing). */
export function enhancedStudy(spec: StudySpec): Uint8Array {
  const frame = spec.rows * spec.columns;
  const pixels = Int16Array.from({ length: frame * spec.slices }, (_, n) => {
    const z = Math.floor(n / frame);
    const p = n % frame;
    return 100 * z + 10 * Math.floor(p / spec.columns) + (p % spec.columns);
  });
  const dataset = {
    _meta: meta(ENHANCED_CT_IMAGE, `${spec.seriesUid}.1`),
    _vrMap: { PixelData: 'OW' },
    ...patient,
    SOPClassUID: ENHANCED_CT_IMAGE,
    SOPInstanceUID: `${spec.seriesUid}.1`,
    SeriesInstanceUID: spec.seriesUid,
    FrameOfReferenceUID: spec.frameOfReference,
    Modality: 'CT',
    NumberOfFrames: spec.slices,
    Rows: spec.rows,
    Columns: spec.columns,
    ...CT_PIXELS,
    SharedFunctionalGroupsSequence: [
      {
        PlaneOrientationSequence: [{ ImageOrientationPatient: [1, 0, 0, 0, 1, 0] }],
        PixelMeasuresSequence: [{ PixelSpacing: spec.spacing, SliceThickness: spec.gap }],
        PixelValueTransformationSequence: [{ RescaleIntercept: 0, RescaleSlope: 1 }],
      },
    ],
    PerFrameFunctionalGroupsSequence: Array.from({ length: spec.slices }, (_, z) => ({
      PlanePositionSequence: [{ ImagePositionPatient: slicePosition(spec, z) }],
    })),
    PixelData: [pixels.buffer],
  };
  return new Uint8Array(dcmjs.data.datasetToBuffer(dataset));
}

export interface SegSegment {
  number: number;
  label?: string;
  /** RecommendedDisplayCIELabValue as stored (0..65535 each). */
  lab?: [number, number, number];
  property?: string;
}

export interface SegFrame {
  /** The segment it shows (a label-map SEG's frames hold numbers instead). */
  segment?: number;
  /** The study slice it lies on. */
  slice: number;
  /** One value per pixel, row by row: 0/1 (binary), 0..255 (fractional), segment numbers (label map). */
  pixels: number[];
  /** Its plane position: the slice's by default, moved by this many mm in LPS; null: none (placed by its source image). */
  shift?: [number, number, number] | null;
  /** The source image it names (the slice's by default; null: none), and its frame there (an enhanced study's). */
  source?: string | null;
  sourceFrame?: number;
}

export interface SegSpec {
  study: StudySpec;
  type: 'BINARY' | 'FRACTIONAL' | 'LABELMAP';
  segments: SegSegment[];
  frames: SegFrame[];
  /** The frame of reference it states (the study's by default). */
  frameOfReference?: string;
  /** NumberOfFrames as stated (the frames' count by default). */
  numberOfFrames?: number;
  /**
   * An encapsulated syntax: each binary frame packed on its own (padded to a byte), or with
   * `unpacked` a byte a pixel (as image codecs hold them), then encoded by `encode`, a fragment a frame.
   */
  encapsulated?: { syntax: string; encode: (frame: Uint8Array) => Uint8Array; unpacked?: boolean };
}

/** Binary frames one bit a pixel, frame after frame with no padding between them, lowest bit first. */
export function packBits(values: number[]): Uint8Array {
  const out = new Uint8Array(Math.ceil(values.length / 8) + (Math.ceil(values.length / 8) % 2));
  values.forEach((v, i) => {
    if (v) out[i >> 3]! |= 1 << (i & 7);
  });
  return out;
}

/** A DICOM SEG of the study, written by dcmjs. */
export function segBytes(spec: SegSpec): Uint8Array {
  const { study } = spec;
  const all = spec.frames.flatMap((f) => f.pixels);
  const pixelData = spec.type === 'BINARY' ? packBits(all) : Uint8Array.from([...all, ...(all.length % 2 ? [0] : [])]);
  // Encapsulated: a frame's bits packed on their own, in exactly as many bytes as they need.
  const fragments = spec.encapsulated
    ? spec.frames.map((f) => {
        const frame = spec.encapsulated!.unpacked
          ? Uint8Array.from(f.pixels)
          : packBits(f.pixels).subarray(0, Math.ceil(f.pixels.length / 8));
        return spec.encapsulated!.encode(frame).slice().buffer;
      })
    : null;
  const perFrame = spec.frames.map((f) => {
    const shift = f.shift === undefined ? [0, 0, 0] : f.shift;
    const source = f.source === undefined ? sopUid(study, f.slice) : f.source;
    return {
      ...(f.segment !== undefined ? { SegmentIdentificationSequence: [{ ReferencedSegmentNumber: f.segment }] } : {}),
      ...(shift ? { PlanePositionSequence: [{ ImagePositionPatient: slicePosition(study, f.slice).map((v, a) => v + shift[a]!) }] } : {}),
      ...(source
        ? {
            DerivationImageSequence: [
              {
                SourceImageSequence: [
                  {
                    ReferencedSOPClassUID: CT_IMAGE,
                    ReferencedSOPInstanceUID: source,
                    ...(f.sourceFrame !== undefined ? { ReferencedFrameNumber: f.sourceFrame } : {}),
                  },
                ],
              },
            ],
          }
        : {}),
    };
  });
  const dataset = {
    _meta: meta(SEG_STORAGE, '1.2.826.0.1.99.7', spec.encapsulated?.syntax),
    _vrMap: { PixelData: 'OB' },
    ...patient,
    SOPClassUID: SEG_STORAGE,
    SOPInstanceUID: '1.2.826.0.1.99.7',
    SeriesInstanceUID: '1.2.826.0.1.99.6',
    FrameOfReferenceUID: spec.frameOfReference ?? study.frameOfReference,
    Modality: 'SEG',
    SegmentationType: spec.type,
    ...(spec.type === 'FRACTIONAL' ? { SegmentationFractionalType: 'PROBABILITY', MaximumFractionalValue: 255 } : {}),
    Rows: study.rows,
    Columns: study.columns,
    NumberOfFrames: spec.numberOfFrames ?? spec.frames.length,
    SamplesPerPixel: 1,
    PhotometricInterpretation: 'MONOCHROME2',
    BitsAllocated: spec.type === 'BINARY' ? 1 : 8,
    BitsStored: spec.type === 'BINARY' ? 1 : 8,
    HighBit: spec.type === 'BINARY' ? 0 : 7,
    PixelRepresentation: 0,
    ReferencedSeriesSequence: [{ SeriesInstanceUID: study.seriesUid }],
    SegmentSequence: spec.segments.map((s) => ({
      SegmentNumber: s.number,
      ...(s.label ? { SegmentLabel: s.label } : {}),
      SegmentAlgorithmType: 'AUTOMATIC',
      ...(s.lab ? { RecommendedDisplayCIELabValue: s.lab } : {}),
      SegmentedPropertyCategoryCodeSequence: [
        { CodeValue: '123037004', CodingSchemeDesignator: 'SCT', CodeMeaning: 'Anatomical Structure' },
      ],
      ...(s.property
        ? { SegmentedPropertyTypeCodeSequence: [{ CodeValue: '10200004', CodingSchemeDesignator: 'SCT', CodeMeaning: s.property }] }
        : {}),
    })),
    SharedFunctionalGroupsSequence: [
      {
        PlaneOrientationSequence: [{ ImageOrientationPatient: [1, 0, 0, 0, 1, 0] }],
        PixelMeasuresSequence: [{ PixelSpacing: study.spacing, SliceThickness: study.gap, SpacingBetweenSlices: study.gap }],
      },
    ],
    PerFrameFunctionalGroupsSequence: perFrame,
    PixelData: fragments ?? [pixelData.buffer],
  };
  return new Uint8Array(dcmjs.data.datasetToBuffer(dataset));
}

/**
 * Frames (a byte a pixel) encoded lossless by the Cornerstone codec builds' encoders, in a process
 * of their own: the encoder and decoder builds of one codec cannot both be loaded in one process
 * (their bindings collide), and the converter loads the decoders.
 */
export function encodeFrames(codec: 'j2k' | 'jpeg-ls', frames: Uint8Array[], width: number, height: number): Uint8Array[] {
  const script = `
    const { createRequire } = require('node:module');
    const require2 = createRequire(process.cwd() + '/');
    (async () => {
      const quiet = { print: () => {}, printErr: () => {} };
      const build = await require2(${JSON.stringify(codec === 'j2k' ? '@cornerstonejs/codec-openjpeg/wasmjs' : '@cornerstonejs/codec-charls/wasmjs')})(quiet);
      const Encoder = build[${JSON.stringify(codec === 'j2k' ? 'J2KEncoder' : 'JpegLSEncoder')}];
      const frames = JSON.parse(require('node:fs').readFileSync(0, 'utf8'));
      const info = { width: ${width}, height: ${height}, bitsPerSample: 8, componentCount: 1, isSigned: false, isUsingColorTransform: false };
      const out = frames.map((b64) => {
        const encoder = new Encoder();
        if (encoder.setDecompositions) encoder.setDecompositions(0); // a small frame has room for no wavelet level
        encoder.getDecodedBuffer(info).set(Buffer.from(b64, 'base64'));
        encoder.encode();
        const bytes = Buffer.from(encoder.getEncodedBuffer()).toString('base64');
        encoder.delete();
        return bytes;
      });
      process.stdout.write(JSON.stringify(out));
    })();
  `;
  const input = JSON.stringify(frames.map((f) => Buffer.from(f).toString('base64')));
  const result = spawnSync(process.execPath, ['-e', script], { input, encoding: 'utf8', cwd: fromRoot(), maxBuffer: 64 * 1024 * 1024 });
  if (result.status !== 0) throw new Error(`the ${codec} encoder failed: ${result.stderr}`);
  return (JSON.parse(result.stdout) as string[]).map((b64) => new Uint8Array(Buffer.from(b64, 'base64')));
}

export const RT_STRUCTURE_SET = '1.2.840.10008.5.1.4.1.1.481.3';

/** A structure of an RT structure set: its number, name, colour, type and closed planar contours (LPS mm points). */
export interface RtRoi {
  number: number;
  name: string;
  colour?: [number, number, number];
  type?: string;
  contours: Array<Array<[number, number, number]>>;
  /** Contours of another geometric type (POINT, OPEN_PLANAR), one point each. */
  points?: Array<[number, number, number]>;
}

/** An RT structure set drawn on the study, written by dcmjs. */
export function rtStructBytes(study: StudySpec, rois: RtRoi[], frameOfReference = study.frameOfReference): Uint8Array {
  const dataset = {
    _meta: meta(RT_STRUCTURE_SET, '1.2.826.0.1.99.9'),
    ...patient,
    SOPClassUID: RT_STRUCTURE_SET,
    SOPInstanceUID: '1.2.826.0.1.99.9',
    SeriesInstanceUID: '1.2.826.0.1.99.8',
    Modality: 'RTSTRUCT',
    StructureSetLabel: 'PLAN',
    ReferencedFrameOfReferenceSequence: [{ FrameOfReferenceUID: frameOfReference }],
    StructureSetROISequence: rois.map((r) => ({ ROINumber: r.number, ROIName: r.name, ReferencedFrameOfReferenceUID: frameOfReference })),
    ROIContourSequence: rois.map((r) => ({
      ReferencedROINumber: r.number,
      ...(r.colour ? { ROIDisplayColor: r.colour } : {}),
      ContourSequence: [
        ...r.contours.map((points) => ({
          ContourGeometricType: 'CLOSED_PLANAR',
          NumberOfContourPoints: points.length,
          ContourData: points.flat(),
        })),
        ...(r.points ?? []).map((p) => ({ ContourGeometricType: 'POINT', NumberOfContourPoints: 1, ContourData: p })),
      ],
    })),
    RTROIObservationsSequence: rois.map((r, k) => ({
      ObservationNumber: k + 1,
      ReferencedROINumber: r.number,
      ...(r.type ? { RTROIInterpretedType: r.type } : {}),
    })),
  };
  return new Uint8Array(dcmjs.data.datasetToBuffer(dataset));
}
