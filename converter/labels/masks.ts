/**
 * A folder of masks, one file a segment, as one segmentation: what TotalSegmentator writes by
 * default (a binary NIfTI per structure, `spleen.nii.gz`, `liver.nii.gz`, ...) and what many tools
 * export. Each mask's nonzero voxels are its segment, named by its file; segment k is the k-th file
 * by path. The masks share one grid (they come from one tool, on the study's grid); where they
 * overlap, a voxel keeps the lowest segment number, as a DICOM SEG's do.
 */
import { InputError } from '../errors';
import type { Inflaters } from '../inflate';
import { readInput } from '../read-input';
import { baseName, type InputSource, type SourceFile, VOLUME_FILE } from '../source';
import type { Limits, Volume, VoxelArray } from '../volume';
import type { ColourTable } from './colour-table';
import { sameGrid } from './grid';

/** A segmentation's largest number of segments (16-bit codes). */
const MAX_MASKS = 65535;

/**
 * The volume files in a folder given as a label source (a mask each, where there are several), or
 * null when it holds none (a DICOM folder: a SEG's series, say).
 */
export function maskFiles(source: InputSource): SourceFile[] | null {
  if (source.kind !== 'folder') return null;
  const masks = source.files().filter((f) => VOLUME_FILE.test(f.path));
  return masks.length ? masks : null;
}

/** One file of a folder as a source of its own (a detached header still finds its data beside it). */
export const fileOf = (source: InputSource, file: SourceFile): InputSource => ({
  name: file.path,
  kind: 'file',
  file,
  files: () => [file],
  at: (path) => source.at(path),
});

/** A mask's name: its file's, without the folder and the extension. */
const maskName = (file: SourceFile) => baseName(file.path).replace(VOLUME_FILE, '').slice(0, 120) || baseName(file.path);

/** The masks read one after another and merged into one label map, with their names and notes. */
export function readMasks(
  source: InputSource,
  masks: SourceFile[],
  limits: Limits,
  inflaters: Inflaters,
): { volume: Volume; table: ColourTable; notes: string[] } {
  if (masks.length > MAX_MASKS) throw new InputError(`the folder holds ${masks.length} masks; a segmentation holds at most ${MAX_MASKS}`);
  let first: Volume | null = null;
  let data: VoxelArray | null = null;
  let overlaps = 0;
  const empty: number[] = [];
  masks.forEach((file, k) => {
    let mask: Volume;
    try {
      mask = readInput(fileOf(source, file), { limits, inflaters, codecs: null });
    } catch (err) {
      if (err instanceof InputError) throw new InputError(`mask ${file.path}: ${err.message}`);
      throw err;
    }
    if (!first) {
      first = mask;
      data = masks.length <= 255 ? new Uint8Array(mask.data.length) : new Uint16Array(mask.data.length);
    } else if (!sameGrid(first, mask)) {
      throw new InputError(
        `mask ${file.path} lies on another grid (${mask.dims.join('×')}) than ${masks[0]!.path} (${first.dims.join('×')}): the masks of one segmentation share one grid`,
      );
    }
    const out = data!;
    const value = k + 1;
    let any = false;
    let held = 0;
    for (let i = 0; i < out.length; i++) {
      const v = mask.data[i]!;
      if (v === 0) continue;
      if (held !== v && held !== 0)
        throw new InputError(`mask ${file.path} holds several label values (${held}, ${v}): give a label map on its own, not among masks`);
      held = v;
      any = true;
      if (out[i] === 0) out[i] = value;
      else overlaps++;
    }
    if (!any) empty.push(k);
  });
  // Empty masks say so here, by name, rather than as table entries the map lacks.
  const table: ColourTable = new Map(masks.flatMap((file, k) => (empty.includes(k) ? [] : [[k + 1, { name: maskName(file) }]])));
  const notes = [
    `${masks.length} mask(s), a segment each, named by their files`,
    ...(empty.length
      ? [
          `${empty.length} mask(s) are empty (${empty
            .slice(0, 5)
            .map((k) => maskName(masks[k]!))
            .join(', ')}${empty.length > 5 ? ', …' : ''})`,
        ]
      : []),
    ...(overlaps ? [`${overlaps} voxel(s) lie in more than one mask: each keeps the lowest segment number`] : []),
  ];
  const base = first!;
  return { volume: { ...base, data: data!, slope: 1, intercept: 0, notes: [] }, table, notes };
}
