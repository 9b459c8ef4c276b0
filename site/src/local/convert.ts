import type { MontageManifest, Vec3 } from '../../../contracts/montage';
import type { SegmentationManifest } from '../../../contracts/segmentation';
import type { SeriesInfo } from '../../../converter/readers/dicom-series';
import type { ConvertMessage, ConvertRequest } from './messages';

/** A problem with a local study, in the converter's words. */
export class LocalStudyError extends Error {
  override name = 'LocalStudyError';
}

/** One series as the choice of series lists it (what --list-series says, no patient identifier). */
export function seriesLabel(s: SeriesInfo): string {
  return `${s.index}. ${s.modality} ${s.description || '(no description)'}: ${s.size}, ${s.slices} slice${s.slices === 1 ? '' : 's'}${s.volume ? '' : ' (not a volume)'}`;
}

/** A folder holding several series: the user picks one, and the conversion is asked again with it. */
export class SeriesChoice extends Error {
  override name = 'SeriesChoice';
  constructor(readonly series: SeriesInfo[]) {
    super(`the folder holds ${series.length} series`);
  }
}

export interface LocalProgress {
  onRead?(bytes: number, total: number): void;
  onVolume?(dims: Vec3): void;
  onSlices?(done: number, total: number): void;
}

export interface LocalMontage {
  manifest: MontageManifest;
  /** The label map's segmentation, when one was given (its files under labels/1/ in `files`). */
  segmentations: SegmentationManifest[];
  /** Every file the converter made (pages, coarse pages, thumbnail, manifest.json), by name. */
  files: Map<string, Blob>;
  notes: string[];
  ms: number;
}

/** Converts picked files in a worker (convert-worker.ts); rejects with LocalStudyError, or SeriesChoice for a folder of several series. */
export function convertLocally(request: ConvertRequest, progress: LocalProgress = {}): Promise<LocalMontage> {
  const worker = new Worker(new URL('./convert-worker.ts', import.meta.url), { type: 'module', name: 'Tessera converter' });
  return new Promise<LocalMontage>((resolve, reject) => {
    worker.addEventListener('message', (event: MessageEvent<ConvertMessage>) => {
      const m = event.data;
      if (m.type === 'read') progress.onRead?.(m.bytes, m.total);
      else if (m.type === 'volume') progress.onVolume?.(m.dims);
      else if (m.type === 'slices') progress.onSlices?.(m.done, m.total);
      else if (m.type === 'series') reject(new SeriesChoice(m.series));
      else if (m.type === 'error') reject(new LocalStudyError(m.message));
      else {
        const files = new Map(
          m.files.map((f) => [f.name, new Blob([f.bytes], { type: f.name.endsWith('.json') ? 'application/json' : 'image/png' })]),
        );
        resolve({ manifest: m.manifest, segmentations: m.segmentations, files, notes: m.notes, ms: m.ms });
      }
    });
    worker.addEventListener('error', (event) => {
      event.preventDefault();
      reject(new LocalStudyError('the converter could not start in this browser'));
    });
    worker.postMessage(request);
  }).finally(() => worker.terminate());
}
