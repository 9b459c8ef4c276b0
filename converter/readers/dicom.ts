/**
 * The two DICOM readers: a series from a folder (the one chosen, or the only volume there is) and
 * one file (a slice, or a multi-frame volume, enhanced or legacy). Both order their slices along the
 * normal and end through dicom-geometry's stackVolume.
 */
import dicomParser from 'dicom-parser';
import type { CodecModules } from '../codecs/decode';
import { needsWasm, TRANSFER_SYNTAXES } from '../codecs/syntaxes';
import { InputError } from '../errors';
import { groupBy } from '../group';
import type { InputSource } from '../source';
import { fourDNote, type DicomReference, type Limits, type Volume } from '../volume';
import { cross, dot, frameGroups, numbers, stackVolume, type DataSet, type V3 } from './dicom-geometry';
import { parseDicomBytes, pixelFormat, readFrame, rescale } from './dicom-pixels';
import { describeSeries, seriesUnder } from './dicom-series';
import { SEG_SOP_CLASS, TAG } from './dicom-tags';

/** Whether a file's first bytes name a transfer syntax that needs a WebAssembly codec (the meta group is read, nothing more). */
export function wasmSyntax(head: Uint8Array): boolean {
  try {
    // The file meta group alone: the dataset after it may be cut anywhere in these first bytes.
    const uid = dicomParser.readPart10Header(head).string(TAG.TransferSyntaxUID) ?? '';
    return Object.hasOwn(TRANSFER_SYNTAXES, uid) && needsWasm(TRANSFER_SYNTAXES[uid]!.codec);
  } catch {
    return false;
  }
}

/**
 * Reads one DICOM series from a folder, ordered by position along the slice normal: the one
 * `series` names (its number in the list or its UID), else the only volume series there is.
 */
export function readDicomSeries(
  source: InputSource,
  limits: Limits,
  codecs: CodecModules | null = null,
  series?: string,
  frame?: number,
): Volume {
  const folder = source.name;
  const passed: string[] = [];
  const found = seriesUnder(source, limits, codecs, passed);
  const list = () => describeSeries(found.map((s) => s.info));
  let chosen: (typeof found)[number] | undefined;
  const notes: string[] = [];
  // Volumes of one series and one geometry that differ only in echo or time are a 4D series:
  // `frame` (else the first) is read, as of a 4D NIfTI. Anything else is a choice of series.
  const fourD = (volumes: typeof found, otherwise: () => InputError) => {
    const first = volumes[0]!.slices[0]!;
    if (volumes.some((v) => v.info.uid !== first.seriesUid || v.slices[0]!.key !== first.key)) throw otherwise();
    const k = frame ?? 0;
    if (!Number.isInteger(k) || k < 0 || k >= volumes.length) throw new InputError(`--frame ${k} is outside 0..${volumes.length - 1}`);
    notes.push(fourDNote(volumes.length, k, frame !== undefined, volumes.map((v) => v.part).join('; ')));
    return volumes[k];
  };
  if (series !== undefined) {
    // A UID names every stack of its series: the one volume among them, the 4D series they make, else the choice is asked for.
    const named = found.filter((s) => s.info.uid === series || String(s.info.index) === series);
    const volumes = named.filter((s) => s.info.volume);
    if (!named.length) throw new InputError(`no series ${series} in ${folder}; it holds:\n${list()}`);
    const choose = () =>
      new InputError(`series ${series} in ${folder} holds ${named.length} stacks; choose one with --series N:\n${list()}`);
    chosen = named.length === 1 ? named[0] : volumes.length === 1 ? volumes[0] : volumes.length > 1 ? fourD(volumes, choose) : undefined;
    if (!chosen) throw choose();
  } else {
    const volumes = found.filter((s) => s.info.volume);
    const choose = () => new InputError(`${folder} holds ${found.length} series; choose one with --series N (or its UID):\n${list()}`);
    if (found.length === 1) chosen = found[0];
    else if (volumes.length === 1) chosen = volumes[0];
    else if (volumes.length > 1) chosen = fourD(volumes, choose);
    else throw choose();
  }
  if (frame !== undefined && !notes.length) throw new InputError('--frame applies to 4D input; this series holds one volume');
  const { slices, info } = chosen!;
  const first = slices[0]!;
  const [row, col] = first.orientation;
  const normal = cross(row, col);
  slices.sort((a, b) => dot(a.position, normal) - dot(b.position, normal));
  const skipped = found.length - 1;
  return stackVolume(
    {
      what: folder,
      row,
      col,
      spacing: first.spacing,
      positions: slices.map((s) => s.position),
      format: first.format,
      modality: first.modality,
      slice: (z) => ({ ...slices[z]!.pixels(), slope: slices[z]!.slope, intercept: slices[z]!.intercept }),
      sameScale: slices.every((s) => s.slope === first.slope && s.intercept === first.intercept),
      first,
      reference: {
        frameOfReference: slices.every((s) => s.frameOfReference === first.frameOfReference) ? first.frameOfReference : '',
        positions: new Map(slices.filter((s) => s.instance).map((s) => [s.instance, s.position])),
      },
      notes: [
        ...(notes.length ? notes : skipped ? [`series ${info.index} of ${found.length} read (${info.uid}); the others were left out`] : []),
        ...passed,
      ],
      perSliceScaleNote: 'slices carry different rescale values: converted to physical values per slice',
    },
    limits,
  );
}

/** A multi-frame file's functional groups: each frame's own value of an attribute, else the shared one, else the top level's. */
function functionalGroups(ds: DataSet, what: string) {
  const groups = frameGroups(ds);
  const fromGroup = (found: DataSet | undefined, tag: string, n: number) => (found?.string(tag) ? numbers(found, tag, n, what) : undefined);
  const value = (k: number, seq: string, tag: string, n: number) => fromGroup(groups.item(k, seq), tag, n) ?? numbers(ds, tag, n, what);
  return {
    frames: groups.frames,
    orientation: (k: number) => value(k, TAG.PlaneOrientationSequence, TAG.ImageOrientationPatient, 6),
    spacing: (k: number) => value(k, TAG.PixelMeasuresSequence, TAG.PixelSpacing, 2) as [number, number],
    /** A frame's own position, when every frame carries one. */
    position: (k: number) => fromGroup(groups.own(k, TAG.PlanePositionSequence), TAG.ImagePositionPatient, 3) as V3 | undefined,
    /** Rescale per frame (the Pixel Value Transformation group), else shared, else the top level's. */
    rescale: (k: number) => {
      const group = groups.item(k, TAG.PixelValueTransformationSequence);
      return group?.string(TAG.RescaleSlope) ? rescale(group) : rescale(ds);
    },
  };
}

/** A file's frame of reference and its frames' positions by SOP instance UID (`uid#n` for frame n of several). */
function fileReference(ds: DataSet, positions: V3[]): DicomReference {
  const uid = (ds.string(TAG.SOPInstanceUID) ?? '').trim();
  const keys = positions.length === 1 ? [uid] : positions.map((_, k) => `${uid}#${k + 1}`);
  return {
    frameOfReference: (ds.string(TAG.FrameOfReferenceUID) ?? '').trim(),
    positions: new Map(uid ? positions.map((p, k) => [keys[k]!, p]) : []),
  };
}

/**
 * The frames of one volume. Where every position holds the same number of frames (echoes or time
 * points of one stack), the file is a 4D series: volume K is the K-th frame at each position, in
 * the file's order, and `frame` chooses it as for a 4D NIfTI.
 */
function volumeOfFrames(positions: V3[], normal: V3, frame: number | undefined, what: string): { chosen: number[]; notes: string[] } {
  const atPosition = groupBy(
    positions.map((_, k) => k),
    (k) => dot(positions[k]!, normal).toFixed(3),
  );
  const counts = new Set(atPosition.map((ks) => ks.length));
  const volumes = counts.size === 1 ? [...counts][0]! : 1;
  if (volumes === 1) {
    if (frame !== undefined) throw new InputError(`--frame applies to 4D input, and ${what} holds one volume`);
    return { chosen: positions.map((_, k) => k), notes: [] };
  }
  const chosen = frame ?? 0;
  if (!Number.isInteger(chosen) || chosen < 0 || chosen >= volumes) throw new InputError(`--frame ${chosen} is outside 0..${volumes - 1}`);
  return {
    chosen: atPosition.map((ks) => ks[chosen]!),
    notes: [fourDNote(volumes, chosen, frame !== undefined, 'frames at each position')],
  };
}

/** Reads one DICOM file: a single slice, or a multi-frame volume (enhanced or legacy). */
export function readDicomFile(bytes: Uint8Array, limits: Limits, frame?: number, codecs: CodecModules | null = null): Volume {
  const what = 'the DICOM file';
  const ds = parseDicomBytes(bytes, what, limits.maxInflatedBytes);
  if ((ds.string(TAG.SOPClassUID) ?? '').trim() === SEG_SOP_CLASS)
    throw new InputError(`${what} is a DICOM SEG (a segmentation), not a study: give it as the label file beside the study it was made on`);
  const frames = ds.intString(TAG.NumberOfFrames) ?? 1;
  if (!(frames >= 1)) throw new InputError(`${what} claims ${frames} frames`);
  const format = pixelFormat(ds, what);
  const groups = functionalGroups(ds, what);
  const iop = groups.orientation(0);
  const spacing = groups.spacing(0);
  for (let k = 1; k < groups.frames; k++) {
    if (groups.orientation(k).some((v, i) => Math.abs(v - iop[i]!) > 1e-4))
      throw new InputError(`${what}'s frame ${k + 1} has another orientation than frame 1; only one stack of parallel frames is read`);
    if (groups.spacing(k).some((v, i) => Math.abs(v - spacing[i]!) > 1e-4))
      throw new InputError(`${what}'s frame ${k + 1} has another pixel spacing than frame 1`);
  }
  const row = iop.slice(0, 3) as V3;
  const col = iop.slice(3, 6) as V3;
  const normal = cross(row, col);
  let positions: V3[];
  if (groups.frames === frames && frames > 1) {
    positions = Array.from({ length: frames }, (_, k) => groups.position(k) ?? (numbers(ds, TAG.ImagePositionPatient, 3, what) as V3));
  } else {
    const origin = numbers(ds, TAG.ImagePositionPatient, 3, what) as V3;
    const gap = ds.floatString(TAG.SpacingBetweenSlices) ?? ds.floatString(TAG.SliceThickness) ?? 1;
    positions = Array.from({ length: frames }, (_, k) => origin.map((v, r) => v + normal[r]! * gap * k) as V3);
  }
  const { chosen, notes } = volumeOfFrames(positions, normal, frame, what);
  const order = chosen.map((k) => ({ k, d: dot(positions[k]!, normal) })).sort((a, b) => a.d - b.d);
  const scales = Array.from({ length: frames }, (_, k) => groups.rescale(k));
  return stackVolume(
    {
      what,
      row,
      col,
      spacing,
      positions: order.map((o) => positions[o.k]!),
      format,
      modality: (ds.string(TAG.Modality) ?? 'OT').trim() || 'OT',
      slice: (z) => {
        const k = order[z]!.k;
        return { ...readFrame(ds, format, k, frames, what, codecs), ...scales[k]! };
      },
      sameScale: scales.every((r) => r.slope === scales[0]!.slope && r.intercept === scales[0]!.intercept),
      first: scales[0]!,
      notes,
      perSliceScaleNote: 'frames carry different rescale values: converted to physical values per frame',
      reference: fileReference(ds, positions),
    },
    limits,
  );
}
