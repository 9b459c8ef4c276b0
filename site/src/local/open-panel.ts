import type { MontageManifest } from '../../../contracts/montage';
import { sha256Hex } from '../../../contracts/digest';
import { fromMemory, type PageSource } from '../raycaster/dom/loader';
import { convertLocally, LocalStudyError, SeriesChoice, seriesLabel, type LocalMontage } from './convert';
import type { PickedFile } from './messages';
import type { SegmentationSource } from '../viewer/segmentation-panel';
import { chosenLabels, fromDrop, fromInput, labelsTitle } from './picked-files';

export interface LocalStudy {
  datasetId: null;
  title: string;
  description: string;
  meta: string;
  manifest: MontageManifest;
  pages: PageSource;
  /** The label map chosen beside it, converted here too (none when none was chosen). */
  segmentations: SegmentationSource[];
}

const mb = (bytes: number) => `${(bytes / 1e6).toFixed(1)} MB`;

/** The figures of a montage for the bar under the title. */
export function describeMontage(manifest: MontageManifest): string {
  return [
    manifest.modality,
    manifest.dims.join(' × '),
    `${manifest.spacing.map((s) => s.toFixed(2)).join(' × ')} mm`,
    manifest.lossyCompression ? 'lossy-compressed source' : null,
    'opened from this computer',
  ]
    .filter(Boolean)
    .join(' · ');
}

/**
 * The viewer's "Open a local study": a file picker, a folder picker and a drop zone; the choice is
 * converted in a worker (convert.ts) with byte and slice progress, and resolves as a study whose
 * pages are answered from memory. A problem is said in the converter's words and the panel stays,
 * so another choice can be made; a folder of several series asks which one.
 */
export function openLocalStudy(ui: { status: HTMLElement; progress: HTMLProgressElement }): Promise<LocalStudy> {
  const { status, progress } = ui;
  const panel = document.getElementById('local-open') as HTMLElement;
  const filesInput = document.getElementById('local-files') as HTMLInputElement;
  const folderInput = document.getElementById('local-folder') as HTMLInputElement;
  const drop = document.getElementById('local-drop') as HTMLElement;
  const seriesRow = document.getElementById('local-series-row') as HTMLElement;
  const seriesSelect = document.getElementById('local-series') as HTMLSelectElement;
  const seriesButton = document.getElementById('local-series-open') as HTMLButtonElement;
  const labelsInput = document.getElementById('local-labels') as HTMLInputElement;
  const namesInput = document.getElementById('local-label-names') as HTMLInputElement;
  // A local study is this browser's alone: nothing to link to, mark on the server or review together.
  for (const element of document.querySelectorAll<HTMLElement>('[data-served-only]')) element.hidden = true;
  document.body.dataset['localStudy'] = 'true';
  // A folder picker (the attribute is not in Astro's types; every current browser knows it).
  folderInput.webkitdirectory = true;
  panel.hidden = false;
  progress.hidden = true;
  document.body.dataset['localOpen'] = 'waiting';
  status.textContent = 'Choose a study on this computer. It is converted here, in this browser; nothing is uploaded.';
  const busy = (on: boolean) => {
    for (const control of [filesInput, folderInput, seriesSelect, seriesButton, labelsInput, namesInput]) control.disabled = on;
    drop.setAttribute('aria-disabled', String(on));
    panel.dataset['busy'] = String(on);
  };
  return new Promise<LocalStudy>((resolve) => {
    let picked: { name: string; files: PickedFile[] } | null = null;
    const convert = async (series?: string) => {
      if (!picked || panel.dataset['busy'] === 'true') return;
      const { name, files } = picked;
      busy(true);
      seriesRow.hidden = true;
      progress.hidden = false;
      progress.value = 0;
      document.body.dataset['localOpen'] = 'converting';
      status.textContent = `Reading ${name}…`;
      let montage: LocalMontage;
      try {
        const labels = await chosenLabels(labelsInput, namesInput);
        montage = await convertLocally(
          { name, files, ...(series !== undefined ? { series } : {}), ...(labels ? { labels } : {}) },
          {
            onRead: (bytes, total) => {
              progress.value = total ? (0.5 * bytes) / total : 0;
              progress.setAttribute('aria-valuetext', `Read ${mb(bytes)} of ${mb(total)}`);
              status.textContent = `Reading ${name}: ${mb(bytes)} of ${mb(total)}`;
            },
            onVolume: (dims) => (status.textContent = `Read a volume of ${dims.join(' × ')} voxels; making its montage…`),
            onSlices: (done, total) => {
              progress.value = 0.5 + (0.5 * done) / total;
              progress.setAttribute('aria-valuetext', `Slice ${done} of ${total}`);
              status.textContent = `Making the montage: slice ${done} of ${total}`;
            },
          },
        );
      } catch (err) {
        busy(false);
        progress.hidden = true;
        document.body.dataset['localOpen'] = 'waiting';
        if (err instanceof SeriesChoice) {
          seriesSelect.replaceChildren(...err.series.map((s) => new Option(seriesLabel(s), String(s.index))));
          seriesRow.hidden = false;
          status.textContent = `${name} holds ${err.series.length} series: choose the one to open.`;
          return;
        }
        status.textContent = `This study could not be opened: ${err instanceof LocalStudyError ? err.message : 'the converter stopped unexpectedly'}.`;
        document.body.dataset['localOpen'] = 'error';
        return;
      }
      panel.hidden = true;
      const manifestFile = montage.files.get('manifest.json')!;
      document.body.dataset['localManifestSha256'] = await sha256Hex(await manifestFile.arrayBuffer());
      document.body.dataset['localConvertMs'] = String(montage.ms);
      document.body.dataset['localOpen'] = 'converted';
      resolve({
        datasetId: null,
        title: name,
        description: [
          `Opened from this computer and converted in this browser in ${(montage.ms / 1000).toFixed(1)} s; nothing was uploaded.`,
          ...montage.notes.map((n) => `Note: ${n}.`),
        ].join(' '),
        meta: describeMontage(montage.manifest),
        manifest: montage.manifest,
        pages: fromMemory(montage.files),
        segmentations: montage.segmentations.map((manifest, k) => {
          const pages = fromMemory(montage.files);
          const name = labelsTitle(labelsInput);
          return { id: `local-${k + 1}`, title: name, manifest, pages: (file, attempt) => pages(`labels/${k + 1}/${file}`, attempt) };
        }),
      });
    };
    const take = (choice: { name: string; files: PickedFile[] }) => {
      if (panel.dataset['busy'] === 'true') return;
      if (choice.files.length === 0) {
        status.textContent = 'Nothing was chosen: pick a file, or a folder of DICOM files.';
        return;
      }
      picked = choice;
      void convert();
    };
    filesInput.addEventListener('change', () => {
      if (filesInput.files?.length) take(fromInput(filesInput.files));
      filesInput.value = '';
    });
    folderInput.addEventListener('change', () => {
      if (folderInput.files?.length) take(fromInput(folderInput.files));
      folderInput.value = '';
    });
    seriesButton.addEventListener('click', () => void convert(seriesSelect.value));
    for (const type of ['dragenter', 'dragover'] as const) {
      drop.addEventListener(type, (event) => {
        event.preventDefault();
        drop.dataset['over'] = 'true';
      });
    }
    drop.addEventListener('dragleave', () => delete drop.dataset['over']);
    drop.addEventListener('drop', (event) => {
      event.preventDefault();
      delete drop.dataset['over'];
      if (!event.dataTransfer) return;
      fromDrop(event.dataTransfer).then(
        take,
        () => (status.textContent = 'The dropped files could not be read; try the file or folder picker.'),
      );
    });
    // The zone works from the keyboard too: Enter or Space opens the file picker.
    drop.addEventListener('keydown', (event) => {
      if (event.key === 'Enter' || event.key === ' ') {
        event.preventDefault();
        filesInput.click();
      }
    });
  });
}
