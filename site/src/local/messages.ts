import type { MontageManifest, Vec3 } from '../../../contracts/montage';
import type { SegmentationManifest } from '../../../contracts/segmentation';
import type { SeriesInfo } from '../../../converter/readers/dicom-series';

/** One picked or dropped file and its path inside what was picked ('/'-separated; a lone file's is its name). */
export interface PickedFile {
  path: string;
  file: File;
}

/** What the page asks the converter worker. */
export interface ConvertRequest {
  /** What was picked, for messages: a file's or a folder's name. */
  name: string;
  files: PickedFile[];
  /** The series to read from a folder holding several (its number or UID). */
  series?: string;
  /** A label map (or a segmentation's masks, a file a segment) to convert onto the study's grid as a segmentation, and the text of its names file. */
  labels?: { files: PickedFile[]; names?: string };
}

/** What the worker answers, in order: progress, then the series to choose from, a result or an error. */
export type ConvertMessage =
  | { type: 'read'; bytes: number; total: number }
  | { type: 'volume'; dims: Vec3 }
  | { type: 'slices'; done: number; total: number }
  | { type: 'series'; series: SeriesInfo[] }
  | {
      type: 'done';
      manifest: MontageManifest;
      /** The label map's segmentation (its files under labels/1/), when one was given. */
      segmentations: SegmentationManifest[];
      files: Array<{ name: string; bytes: ArrayBuffer }>;
      notes: string[];
      ms: number;
    }
  | { type: 'error'; message: string };
