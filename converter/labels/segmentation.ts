/**
 * A label map to a segmentation of a study: codes (codes.ts), placed on the study's grid
 * (grid.ts), measured there at full resolution (statistics.ts), named and coloured (a colour
 * table, or the palette), reduced by the most frequent code where the study is downsampled
 * (reduce.ts), and written as label pages in the montage's tile layout with their manifest.
 */
import type { Vec3 } from '../../contracts/montage';
import { planPages } from '../../contracts/montage';
import { LABEL_FORMAT, LABEL_VERSION, labelEncodingFor, type Segment, type SegmentationManifest } from '../../contracts/segmentation';
import { InputError } from '../errors';
import { manifestBytes, writePages, type MontageFile } from '../pages';
import type { DeflateSegment } from '../png';
import { toClosestCanonical } from '../reorient';
import type { Volume } from '../volume';
import { labelCodes } from './codes';
import { parseColourTable, type ColourTable } from './colour-table';
import { paletteColour } from './colours';
import { resampleNearest, sameGrid } from './grid';
import { reduceByMode } from './reduce';
import { measureSegments, type StudyValues } from './statistics';

/** A label map read (a Volume of integer values), with the text of its names file if one was given. */
export interface LabelInput {
  volume: Volume;
  names?: string;
  /** Names and colours already read (a DICOM SEG's segment table), instead of a names file. */
  table?: ColourTable;
  /** What it was read from (a label map by default), and what its reader says of it. */
  source?: SegmentationManifest['source'];
  notes?: string[];
}

/** A segmentation on a study's full-resolution grid, before its pages are written. */
export interface PreparedSegmentation {
  codes: Uint8Array | Uint16Array;
  dims: Vec3;
  segments: Segment[];
  unit: string;
  source: SegmentationManifest['source'];
  notes: string[];
}

/** The segment table: each value's name and colour (from the table, else the palette) and measures. */
export function segmentTable(values: number[], measures: ReturnType<typeof measureSegments>, table: ColourTable | null): Segment[] {
  return values.map((value, k) => {
    const given = table?.get(value);
    const m = measures[k]!;
    return {
      value,
      name: given?.name ?? `Segment ${value}`,
      colour: given?.colour ?? paletteColour(k),
      ...(given?.property ? { property: given.property } : {}),
      voxels: m.voxels,
      volumeMl: m.volumeMl,
      centroidRas: m.centroidRas,
      box: m.box,
      mean: m.mean,
      sd: m.sd,
    };
  });
}

/** Notes on names: values the table names that the map lacks, and values it leaves unnamed. */
function tableNotes(values: number[], table: ColourTable | null): string[] {
  if (!table) return [];
  const present = new Set(values);
  const unnamed = values.filter((v) => !table.has(v));
  const absent = [...table.keys()].filter((v) => v !== 0 && !present.has(v));
  return [
    ...(unnamed.length
      ? [`${unnamed.length} label value(s) not in the names file got default names (${unnamed.slice(0, 5).join(', ')})`]
      : []),
    ...(absent.length ? [`${absent.length} named label(s) do not occur in the label map (${absent.slice(0, 5).join(', ')})`] : []),
  ];
}

/**
 * A label map placed on `study` (a canonical, full-resolution volume): as it is when it shares the
 * grid, otherwise sampled by nearest voxel through both affines (with a note); measured against
 * the study's values. Without a study, on the label map's own (canonical) grid, without mean and SD.
 */
export function prepareSegmentation(input: LabelInput, study: Volume | null): PreparedSegmentation {
  const labels = toClosestCanonical(input.volume);
  const table = input.table ?? (input.names !== undefined ? parseColourTable(input.names) : null);
  const { codes: own, values } = labelCodes(labels);
  const notes = [...(input.notes ?? []), ...tableNotes(values, table)];
  let codes = own;
  let grid = { dims: labels.dims, affine: labels.affine };
  if (study) {
    const target = { dims: study.dims, affine: study.affine };
    if (!sameGrid(grid, target)) {
      const placed = resampleNearest(own, grid, target);
      codes = placed.codes;
      const total = study.dims[0] * study.dims[1] * study.dims[2];
      notes.push(
        `the label map (${labels.dims.join('×')}) lies on another grid: resampled (nearest) onto the study's ${study.dims.join('×')}` +
          (placed.inside < total ? `, covering ${((100 * placed.inside) / total).toFixed(1)}% of it` : ''),
      );
    }
    grid = target;
  }
  const values3: StudyValues | null = study ? { data: study.data, slope: study.slope, intercept: study.intercept } : null;
  const measures = measureSegments(codes, grid.dims, grid.affine, values.length, values3);
  const empty = measures.filter((m) => m.voxels === 0).length;
  if (study && empty === values.length) throw new InputError('no labelled voxel of the label map falls inside the study');
  if (empty) notes.push(`${empty} segment(s) have no voxel on the study's grid`);
  return {
    codes,
    dims: grid.dims,
    segments: segmentTable(values, measures, table),
    unit: study?.unit ?? '',
    source: input.source ?? 'labelmap',
    notes,
  };
}

/**
 * Writes a segmentation's label pages and then its manifest under `folder` (`<folder>/page-000.png`,
 * …, `<folder>/manifest.json`), on `dims` (the montage's: reduced by the most frequent code when
 * smaller than the prepared grid).
 */
export async function writeSegmentation(
  prepared: PreparedSegmentation,
  dims: Vec3,
  folder: string,
  io: { deflate: DeflateSegment; write(file: MontageFile): void | Promise<void>; maxSide: number; maxPixels: number },
): Promise<SegmentationManifest> {
  const same = dims.every((n, a) => n === prepared.dims[a]);
  const codes = same ? prepared.codes : reduceByMode(prepared.codes, prepared.dims, dims, prepared.segments.length);
  const encoding = labelEncodingFor(prepared.segments.length);
  const pages = await writePages(
    { deflate: io.deflate, write: ({ name, bytes }) => io.write({ name: `${folder}/${name}`, bytes }) },
    { codes, sixteen: encoding.kind === 'label16' },
    dims,
    planPages(dims, io.maxSide, io.maxPixels),
    'page',
  );
  const notes = same ? prepared.notes : [...prepared.notes, `labels reduced to ${dims.join('×')} by the most frequent label`];
  const manifest: SegmentationManifest = {
    format: LABEL_FORMAT,
    version: LABEL_VERSION,
    dims,
    encoding,
    unit: prepared.unit,
    source: prepared.source,
    segments: prepared.segments,
    pages,
    notes,
  };
  await io.write({ name: `${folder}/manifest.json`, bytes: manifestBytes(manifest) });
  return manifest;
}
