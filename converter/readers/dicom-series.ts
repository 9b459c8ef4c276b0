/**
 * The DICOM series in a folder (a disc or PACS export): each file's header read for its series and
 * geometry, grouped and described for --list-series and the page's series choice (no patient
 * identifier), with each slice's pixels read only when its volume is assembled.
 */
import dicomParser from 'dicom-parser';
import type { CodecModules } from '../codecs/decode';
import { InputError } from '../errors';
import { groupBy } from '../group';
import { readWhole, type InputSource, type SourceFile } from '../source';
import { voxelsFrom, type Limits, type ScalarType, type VoxelArray } from '../volume';
import { numbers, type DataSet, type V3 } from './dicom-geometry';
import {
  colourOf,
  nativePixelOffset,
  parseDicomBytes,
  pixelFormat,
  readFrame,
  rescale,
  syntaxOf,
  toStored,
  type PixelFormat,
} from './dicom-pixels';
import { SEG_SOP_CLASS, TAG } from './dicom-tags';

/** True when the bytes carry the DICOM preamble ("DICM" at offset 128). */
export function isDicom(bytes: Uint8Array): boolean {
  return bytes.byteLength >= 132 && bytes[128] === 0x44 && bytes[129] === 0x49 && bytes[130] === 0x43 && bytes[131] === 0x4d;
}

/** Whether a file's first bytes are a DICOM file of this SOP class (its meta group's). */
export function isDicomOfClass(head: Uint8Array, sopClass: string): boolean {
  if (!isDicom(head)) return false;
  try {
    return (dicomParser.readPart10Header(head).string(TAG.MediaStorageSOPClassUID) ?? '').trim() === sopClass;
  } catch {
    return false;
  }
}

export /** What every slice of a series must share, and its own position and pixels. */
interface Slice {
  key: string;
  /** Its echo and temporal position ('' where the file states none): a series may hold a stack of each. */
  echo: string;
  phase: string;
  seriesUid: string;
  description: string;
  rows: number;
  columns: number;
  type: ScalarType;
  format: PixelFormat;
  orientation: [V3, V3];
  spacing: [number, number];
  position: V3;
  slope: number;
  intercept: number;
  modality: string;
  /** Its SOP instance UID and frame of reference ('' when it states none): where a DICOM SEG finds it. */
  instance: string;
  frameOfReference: string;
  /** Its stored values (read from the file when the volume is assembled), and whether they were lossy-compressed. */
  pixels: () => { values: VoxelArray; lossy: boolean };
}

const HEAD_BYTES = 64 * 1024;

/**
 * One slice of a series: only its header is read here (the first 64 KiB, or all of it when the
 * header is longer); its pixels are read from the file when the volume is assembled, so a series
 * costs the volume and one slice of memory, not every file at once.
 */
function readSlice(file: SourceFile, what: string, limits: Limits, codecs: CodecModules | null): Slice | NotASlice | null {
  const size = file.size;
  if (size > limits.maxInflatedBytes) throw new InputError(`${what} is ${size} bytes, over the limit of ${limits.maxInflatedBytes}`);
  let head = file.read(0, Math.min(size, HEAD_BYTES));
  if (!isDicom(head)) return null;
  let ds: DataSet;
  try {
    ds = dicomParser.parseDicom(head, { untilTag: TAG.PixelData });
  } catch {
    ds = parseDicomBytes((head = readWhole(file, limits)), what, limits.maxInflatedBytes, true);
  }
  // A deflated dataset is read whole (its header is inside the deflated stream).
  if (syntaxOf(ds, what).deflated) ds = parseDicomBytes(readWhole(file, limits), what, limits.maxInflatedBytes, true);
  // A segmentation beside the series (a PACS export may hold one) is not one of its slices.
  if ((ds.string(TAG.SOPClassUID) ?? '').trim() === SEG_SOP_CLASS) return null;
  const not = whyNotASlice(ds);
  if (not) return { not };
  const format = pixelFormat(ds, what);
  const native = format.syntax.codec === 'native' && !format.syntax.deflated && !ds.elements[TAG.PixelData]?.encapsulatedPixelData;
  const iop = numbers(ds, TAG.ImageOrientationPatient, 6, what);
  const orientation: [V3, V3] = [iop.slice(0, 3) as V3, iop.slice(3, 6) as V3];
  const spacing = numbers(ds, TAG.PixelSpacing, 2, what) as [number, number];
  const position = numbers(ds, TAG.ImagePositionPatient, 3, what) as V3;
  const { slope, intercept } = rescale(ds);
  const key = [
    ds.string(TAG.SeriesInstanceUID) ?? '',
    format.rows,
    format.columns,
    format.type,
    iop.map((v) => v.toFixed(4)).join(','),
    spacing.map((v) => v.toFixed(4)).join(','),
  ].join('|');
  return {
    key,
    echo: (ds.string(TAG.EchoNumbers) ?? '').trim(),
    phase: (ds.string(TAG.TemporalPositionIdentifier) ?? '').trim(),
    seriesUid: (ds.string(TAG.SeriesInstanceUID) ?? '').trim(),
    description: (ds.string(TAG.SeriesDescription) ?? '').trim().slice(0, 64),
    rows: format.rows,
    columns: format.columns,
    type: format.type,
    format,
    orientation,
    spacing,
    position,
    slope,
    intercept,
    modality: (ds.string(TAG.Modality) ?? 'OT').trim() || 'OT',
    instance: (ds.string(TAG.SOPInstanceUID) ?? '').trim(),
    frameOfReference: (ds.string(TAG.FrameOfReferenceUID) ?? '').trim(),
    // Read only now, so a series costs the volume and one file of memory: native pixel data by its
    // offset (no second parse), encapsulated or deflated data from the whole file parsed to its end.
    pixels: () =>
      native
        ? nativePixels(file, ds, format, what)
        : readFrame(parseDicomBytes(readWhole(file, limits), what, limits.maxInflatedBytes), format, 0, 1, what, codecs),
  };
}

/** A DICOM object in the folder that is no slice of any volume, and what kind of object it is instead. */
interface NotASlice {
  not: string;
}

const SECONDARY_CAPTURE = '1.2.840.10008.5.1.4.1.1.7';

/**
 * Why an object cannot be a slice of a volume (null: it may be one). A disc or PACS export holds
 * such objects beside its series (structured reports, key images, plans, dose screenshots), so they
 * are passed over rather than refusing the folder; a slice that only lacks what a slice needs (its
 * geometry, say) is still refused by name.
 */
function whyNotASlice(ds: DataSet): string | null {
  if (!ds.elements[TAG.PixelData]) return 'objects with no image (reports, plans and others that are not scans)';
  if (colourOf(ds)) return 'colour images';
  if ((ds.intString(TAG.NumberOfFrames) ?? 1) > 1) return 'multi-frame files (convert one on its own, not inside a series folder)';
  const sopClass = (ds.string(TAG.SOPClassUID) ?? '').trim();
  if ((sopClass === SECONDARY_CAPTURE || sopClass.startsWith(`${SECONDARY_CAPTURE}.`)) && !ds.elements[TAG.ImageOrientationPatient])
    return 'secondary captures without geometry (pictures, not slices)';
  return null;
}

/** A native slice's pixels read by their offset in the file (no second parse), checked as readFrame checks them. */
function nativePixels(file: SourceFile, ds: DataSet, format: PixelFormat, what: string): { values: VoxelArray; lossy: boolean } {
  const pixel = ds.elements[TAG.PixelData];
  if (!pixel) throw new InputError(`${what} has no pixel data`);
  const offset = nativePixelOffset(pixel, format, 1, what, file.size);
  const values = voxelsFrom(
    file.read(offset, format.rows * format.columns * (format.bitsAllocated / 8)),
    0,
    format.rows * format.columns,
    format.type,
    format.syntax.littleEndian,
  );
  return { values: toStored(values, format), lossy: format.lossyBefore };
}

/** A series found in a folder: what --list-series prints (no patient identifier). */
export interface SeriesInfo {
  /** 1-based, in the order listed (by description, then UID). */
  index: number;
  uid: string;
  modality: string;
  description: string;
  /** Columns × rows of its slices (the first slice's, when they differ). */
  size: string;
  slices: number;
  /** A stack of at least three parallel slices of one size: a volume, not a localiser or a single image. */
  volume: boolean;
}

/**
 * A series' slices as stacks: one per geometry (size, pixel type, orientation, spacing), and where
 * positions repeat, one per echo and temporal position, so that a dual-echo series, a dynamic one,
 * or one with its localisers offers each stack to choose instead of being refused as a whole. A
 * file stored twice (the same SOP instance, as a disc may copy it) counts once. Each stack of a
 * series with several is named by what sets it apart.
 */
function stacksOf(slices: Slice[]): Array<{ slices: Slice[]; part: string }> {
  const seen = new Set<string>();
  const unique = slices.filter((s) => !s.instance || (!seen.has(s.instance) && seen.add(s.instance)));
  // Echo and temporal position split a stack only where its positions repeat: a volume whose
  // slices each state their own echo (or phase) stays one.
  const stacks = groupBy(unique, (s) => s.key).flatMap((group) =>
    new Set(group.map((s) => s.position.map((v) => v.toFixed(3)).join())).size === group.length
      ? [group]
      : groupBy(group, (s) => `${s.echo}|${s.phase}`),
  );
  // In an order that does not depend on the files' order: by echo, temporal position, then the largest stack first.
  const byNumber = (a: string, b: string) => Number(a) - Number(b) || a.localeCompare(b);
  const list = stacks.sort(
    (a, b) =>
      byNumber(a[0]!.echo, b[0]!.echo) || byNumber(a[0]!.phase, b[0]!.phase) || b.length - a.length || a[0]!.key.localeCompare(b[0]!.key),
  );
  if (list.length === 1) return [{ slices: list[0]!, part: '' }];
  const varies = (pick: (s: Slice) => string) => new Set(list.map((l) => pick(l[0]!))).size > 1;
  const echoes = varies((s) => s.echo);
  const phases = varies((s) => s.phase);
  const geometry = varies((s) => s.key);
  return list.map((stack, k) => {
    const first = stack[0]!;
    const names = [
      ...(echoes ? [`echo ${first.echo || '?'}`] : []),
      ...(phases ? [`phase ${first.phase || '?'}`] : []),
      ...(geometry ? [`stack ${k + 1} of ${list.length}`] : []),
    ];
    return { slices: stack, part: names.join(', ') };
  });
}

/**
 * The DICOM slices under a folder, grouped by series (a series by its stacks, where it holds
 * several, each with what sets it apart in `part`) and described; what was passed over as no
 * slice is said in `notes`, when given.
 */
export function seriesUnder(
  source: InputSource,
  limits: Limits,
  codecs: CodecModules | null,
  notes?: string[],
): Array<{ info: SeriesInfo; slices: Slice[]; part: string }> {
  const folder = source.name;
  const groups = new Map<string, Slice[]>();
  const passedOver = new Map<string, number>();
  for (const file of source.files()) {
    const slice = readSlice(file, `slice ${file.path}`, limits, codecs);
    if (!slice) continue;
    if ('not' in slice) {
      passedOver.set(slice.not, (passedOver.get(slice.not) ?? 0) + 1);
      continue;
    }
    const group = groups.get(slice.seriesUid) ?? [];
    group.push(slice);
    groups.set(slice.seriesUid, group);
  }
  const counts = [...passedOver]
    .sort(([a], [b]) => a.localeCompare(b))
    .map(([not, n]) => `${not}: ${n}`)
    .join('; ');
  if (groups.size === 0 && passedOver.size > 0)
    throw new InputError(`${folder} holds no slice of a grayscale volume; passed over: ${counts}`);
  if (passedOver.size > 0) notes?.push(`passed over what is no slice of a volume: ${counts}`);
  if (groups.size === 0) throw new InputError(`${folder} holds no DICOM file`);
  return [...groups.entries()]
    .flatMap(([uid, all]) =>
      stacksOf(all).map(({ slices, part }) => {
        const first = slices[0]!;
        return { uid, slices, first, part, description: part ? `${first.description} (${part})`.trim() : first.description };
      }),
    )
    .sort((a, b) => a.description.localeCompare(b.description) || a.uid.localeCompare(b.uid))
    .map(({ uid, slices, first, part, description }, i) => ({
      slices,
      part,
      info: {
        index: i + 1,
        uid,
        modality: first.modality,
        description,
        size: `${first.columns}×${first.rows}`,
        slices: slices.length,
        volume: slices.length >= 3,
      },
    }));
}

/** The series in a folder (a disc export, with or without DICOMDIR), for --list-series. */
export function listDicomSeries(source: InputSource, limits: Limits): SeriesInfo[] {
  // Headers only: no pixels are read (compressed series need no codecs to be listed).
  return seriesUnder(source, limits, null).map((s) => s.info);
}

/** One line per series, as --list-series prints it and a refusal lists them. */
export function describeSeries(list: SeriesInfo[]): string {
  return list
    .map(
      (s) =>
        `  ${s.index}. ${s.uid}  ${s.modality}  ${s.description ? `"${s.description}"` : '(no description)'}  ${s.size}, ${s.slices} slice${s.slices === 1 ? '' : 's'}${s.volume ? '' : ' (not a volume)'}`,
    )
    .join('\n');
}
