/**
 * 3D Slicer's segmentation files (.seg.nrrd): a NRRD label map whose header names its segments in
 * key/value pairs (SegmentN_ID, _Name, _Color as three numbers 0..1, _LabelValue, _Layer, _Tags),
 * as Slicer's segmentation storage node writes and reads them. Segments that do not overlap share
 * one 3D label map; overlapping ones are kept in further layers (a 4D file whose first axis is the
 * list of layers). A segment without a layer is in its own (layer N for segment N, the files of
 * Slicer before 4.11); without a label value it is 1.
 *
 * A study's segmentation holds one segment a voxel, so the layers are merged: where they overlap,
 * the later layer's segment shows (Slicer put it in a layer of its own because it overlaps the
 * earlier ones), with a note of how many voxels that is.
 */
import { InputError } from '../errors';
import type { NrrdImage } from '../readers/nrrd';
import type { Volume, VoxelArray } from '../volume';
import type { Rgb } from './colours';
import type { ColourTable } from './colour-table';

const WHAT = 'the 3D Slicer segmentation';
const MAX_NAME = 120;
/** The largest label value a segment may have (a segmentation's codes are 16-bit at most). */
const MAX_LABEL = 65535;

/** True when a NRRD's key/value pairs describe 3D Slicer segments (its reader's own test: a first segment's ID). */
export function isSlicerSegmentation(keys: Map<string, string>): boolean {
  return keys.has('Segment0_ID');
}

interface SlicerSegment {
  layer: number;
  labelValue: number;
  name: string;
  colour?: Rgb;
  property?: string;
}

/** A whole number in `text`, or `fallback` where the key is absent. */
function whole(text: string | undefined, fallback: number, where: string, max: number): number {
  if (text === undefined) return fallback;
  const value = Number(text.trim());
  if (!/^\s*\d+\s*$/.test(text) || value > max)
    throw new InputError(`${WHAT}'s ${where} is ${JSON.stringify(text.slice(0, 40))}, not a whole number up to ${max}`);
  return value;
}

/** "r g b", each 0..1, as bytes; none where absent or not three numbers in range. */
function colourOf(text: string | undefined): Rgb | undefined {
  const parts = text?.trim().split(/\s+/).map(Number);
  if (parts?.length !== 3 || !parts.every((v) => Number.isFinite(v) && v >= 0 && v <= 1)) return undefined;
  return parts.map((v) => Math.round(v * 255)) as Rgb;
}

/**
 * What the segment is, from its tags' terminology entry
 * ("TerminologyEntry:context~category~type~modifier~...", each code "scheme^value^meaning"): the type's meaning.
 */
function propertyOf(tags: string | undefined): string | undefined {
  const entry = tags?.split('|').find((tag) => tag.startsWith('TerminologyEntry:'));
  const meaning = entry?.slice('TerminologyEntry:'.length).split('~')[2]?.split('^')[2]?.trim();
  return meaning ? meaning.slice(0, MAX_NAME) : undefined;
}

/** The segments the header describes, in their order (Segment0, Segment1, ... while their IDs go on). */
function segmentsOf(keys: Map<string, string>, layers: number): SlicerSegment[] {
  const segments: SlicerSegment[] = [];
  for (let n = 0; keys.has(`Segment${n}_ID`); n++) {
    const key = (field: string) => keys.get(`Segment${n}_${field}`);
    const layer = whole(key('Layer'), n, `segment ${n}'s layer`, Number.MAX_SAFE_INTEGER);
    if (layer >= layers) throw new InputError(`${WHAT}'s segment ${n} is in layer ${layer}, but the file holds ${layers} layer(s)`);
    const labelValue = whole(key('LabelValue'), 1, `segment ${n}'s label value`, MAX_LABEL);
    if (labelValue === 0) throw new InputError(`${WHAT}'s segment ${n} has label value 0, which is the background`);
    const name = (key('Name')?.trim() || key('ID')!.trim() || `Segment ${n + 1}`).slice(0, MAX_NAME);
    const colour = colourOf(key('Color'));
    const property = propertyOf(key('Tags'));
    const twin = segments.find((s) => s.layer === layer && s.labelValue === labelValue);
    if (twin) throw new InputError(`${WHAT}'s segments "${twin.name}" and "${name}" are both value ${labelValue} of layer ${layer}`);
    segments.push({ layer, labelValue, name, ...(colour ? { colour } : {}), ...(property ? { property } : {}) });
  }
  return segments;
}

/**
 * The label map of a 3D Slicer segmentation, its segment table and notes. One layer keeps its
 * label values; several are merged, segment k (from 1, in the header's order) taking value k.
 */
export function readSlicerSegmentation(image: NrrdImage): { volume: Volume; table: ColourTable; notes: string[] } {
  const { volume, frames, keys } = image;
  if (volume.dims.every((n) => n === 1))
    throw new InputError(
      `${WHAT} holds no segment data (Slicer writes a single voxel for a segmentation with no segments or only empty ones)`,
    );
  const segments = segmentsOf(keys, frames.length);
  const used = [...new Set(segments.map((s) => s.layer))];
  const keepValues = used.length === 1;
  const valueOf = (k: number) => (keepValues ? segments[k]!.labelValue : k + 1);
  // Per layer, its label values' output values (0: no segment).
  const lookup = frames.map((_, layer) => {
    const own = segments.flatMap((s, k) => (s.layer === layer ? [[s.labelValue, valueOf(k)] as const] : []));
    const table = new Uint32Array(Math.max(0, ...own.map(([v]) => v)) + 1);
    for (const [v, out] of own) table[v] = out;
    return table;
  });
  const largest = Math.max(0, ...segments.map((_, k) => valueOf(k)));
  const count = volume.data.length;
  const data: VoxelArray = largest <= 255 ? new Uint8Array(count) : new Uint16Array(count);
  let overlaps = 0;
  let unnamed = 0;
  for (const layer of used.sort((a, b) => a - b)) {
    const voxels = frames[layer]!;
    const table = lookup[layer]!;
    for (let i = 0; i < count; i++) {
      const v = voxels[i]!;
      if (v === 0) continue;
      const out = Number.isInteger(v) && v > 0 && v < table.length ? table[v]! : 0;
      if (out === 0) {
        unnamed++;
        continue;
      }
      if (data[i] !== 0) overlaps++;
      data[i] = out;
    }
  }
  const table: ColourTable = new Map(
    segments.map((s, k) => [
      valueOf(k),
      { name: s.name, ...(s.colour ? { colour: s.colour } : {}), ...(s.property ? { property: s.property } : {}) },
    ]),
  );
  const notes = [
    `a 3D Slicer segmentation of ${segments.length} segment(s)${used.length > 1 ? ` in ${used.length} layers, merged` : ''}`,
    ...(overlaps
      ? [`${overlaps} voxel(s) lie in more than one segment (the file's layers overlap): each shows the segment of the later layer`]
      : []),
    ...(unnamed ? [`${unnamed} voxel(s) hold values that no segment of the file names; they were left out`] : []),
  ];
  return { volume: { ...volume, data, notes: [] }, table, notes };
}
