/**
 * The admin page's "Import from PACS": a DICOMweb endpoint and its credentials (kept in this
 * tab's memory only, sent to the PACS alone), a QIDO-RS search, the studies found and a study's
 * series, and "Import" on a series: its instances retrieved by WADO-RS here (a few at a time, each
 * tried again after a failure that may pass; Cancel stops them), converted in this browser as an
 * upload is, and uploaded through the same verified, resumable path. Only the montage and the
 * title typed here reach Tessera. Nothing of it is kept in browser storage: an import stopped by a
 * reload is made again, and the upload then sends only what the server lacks.
 */
import type { PacsList } from '../../../contracts/api/pacs';
import { dicomWebClient, retrieveSeries, type DicomWebAuth, type SeriesHit, type StudyHit } from '../../../converter/dicomweb/client';
import { convertLocally, SeriesChoice, seriesLabel, type LocalMontage } from '../local/convert';
import { api } from '../ui/api';
import { button, cell, el, byId } from '../ui/dom';
import type { AdminContext } from './context';
import { failureReason, uploadMontage } from './upload-section';
import { InputError } from '../../../converter/errors';

const value = (id: string) => byId<HTMLInputElement>(id).value.trim();
/** A date input's value as DICOM's YYYYMMDD ('' when empty). */
const dicomDate = (id: string) => value(id).replaceAll('-', '');

function authOf(): DicomWebAuth {
  const kind = byId<HTMLSelectElement>('pacs-auth').value;
  if (kind === 'basic') return { kind, user: value('pacs-user'), password: byId<HTMLInputElement>('pacs-password').value };
  if (kind === 'bearer') return { kind, token: byId<HTMLInputElement>('pacs-token').value };
  return { kind: 'none' };
}

/** The DICOMweb URL typed, if its origin is one this deployment allows; else why not. */
function endpoint(allowed: readonly string[]): { base: string } | { refused: string } {
  let url: URL;
  try {
    url = new URL(value('pacs-url'));
  } catch {
    return { refused: 'Give the PACS’s DICOMweb URL first (https://…/dicom-web).' };
  }
  if (!allowed.includes(url.origin))
    return {
      refused: `${url.origin} is not a PACS this deployment allows (${allowed.length ? allowed.join(', ') : 'none is configured'}); an admin of the deployment adds it to PACS_ORIGINS.`,
    };
  return { base: url.href };
}

function studyRow(s: StudyHit, show: () => void): HTMLTableRowElement {
  const date = s.date.length === 8 ? `${s.date.slice(0, 4)}-${s.date.slice(4, 6)}-${s.date.slice(6)}` : s.date;
  const what = s.description || s.uid;
  return el(
    'tr',
    {},
    {},
    cell(s.patientName),
    cell(s.patientId),
    cell(date),
    cell(s.accession),
    cell(s.description),
    cell(s.modalities.join(', ')),
    cell(button('Series', `Series of ${what}`, show)),
  );
}

function seriesRow(s: SeriesHit, k: number, start: () => void): HTMLTableRowElement {
  const name = `${s.number ?? k + 1}: ${s.description || s.modality}`;
  return el(
    'tr',
    {},
    {},
    cell(String(s.number ?? '')),
    cell(s.modality),
    cell(s.description),
    cell(String(s.instances ?? '')),
    cell(button('Import', `Import series ${name}`, start)),
  );
}

export function mountPacsImport(ctx: AdminContext): void {
  const form = byId<HTMLFormElement>('pacs-form');
  const status = byId('pacs-status');
  const progress = byId<HTMLProgressElement>('pacs-progress');
  const cancel = byId<HTMLButtonElement>('pacs-cancel');
  const studies = byId<HTMLTableElement>('pacs-studies');
  const seriesTable = byId<HTMLTableElement>('pacs-series');
  let allowed: string[] = [];
  let running: AbortController | null = null;
  // A series of several stacks (echoes, time points, localisers) asks which to import. Its
  // instances are kept meanwhile, so importing the stack chosen does not retrieve them again.
  const stackRow = byId('pacs-stack-row');
  const stack = byId<HTMLSelectElement>('pacs-stack');
  let held: { series: string; files: Array<{ path: string; file: File }> } | null = null;
  const say = (text: string, fraction?: number) => {
    status.textContent = text;
    if (fraction !== undefined) progress.value = fraction;
  };
  void api<PacsList>('GET', '/api/admin/pacs')
    .then(({ origins }) => {
      allowed = origins;
      byId('pacs-origins').textContent = origins.length ? origins.join(', ') : 'none';
    })
    .catch(() => undefined);
  const authSelect = byId<HTMLSelectElement>('pacs-auth');
  authSelect.addEventListener('change', () => {
    byId('pacs-user-row').hidden = byId('pacs-password-row').hidden = authSelect.value !== 'basic';
    byId('pacs-token-row').hidden = authSelect.value !== 'bearer';
  });
  const client = (signal?: AbortSignal) => {
    const where = endpoint(allowed);
    if ('refused' in where) throw new InputError(where.refused);
    return dicomWebClient({ base: where.base, auth: authOf(), ...(signal ? { signal } : {}) });
  };

  const importSeries = async (study: StudyHit, series: SeriesHit) => {
    const title = value('pacs-import-title');
    if (!title) return say('Give the imported study a title first (it is what the dataset is called; nothing of the PACS names it).');
    if (running) return say('An import is under way; cancel it first.');
    running = new AbortController();
    cancel.hidden = false;
    progress.hidden = false;
    progress.value = 0;
    try {
      const signal = running.signal;
      const retrieve = async () =>
        (
          await retrieveSeries(client(signal), study.uid, series.uid, {
            onInstance: (done, total) => say(`Retrieving: instance ${done} of ${total}`, (0.3 * done) / total),
          })
        ).map((x, k) => {
          const name = `instance-${String(k + 1).padStart(5, '0')}.dcm`;
          return { path: name, file: new File([x.bytes as Uint8Array<ArrayBuffer>], name) };
        });
      const stacks = held?.series === series.uid ? held : null;
      const files = stacks?.files ?? (await retrieve());
      const chosen = stacks && stack.value ? { series: stack.value } : {};
      let montage: LocalMontage;
      try {
        montage = await convertLocally(
          { name: 'PACS series', files, ...chosen },
          { onSlices: (done, total) => say(`Converting: slice ${done} of ${total}`, 0.3 + (0.2 * done) / total) },
        );
      } catch (err) {
        if (!(err instanceof SeriesChoice)) throw err;
        stack.replaceChildren(...err.series.map((s) => new Option(seriesLabel(s), String(s.index))));
        stack.value = String(err.series.find((s) => s.volume)?.index ?? 1);
        stackRow.hidden = false;
        held = { series: series.uid, files };
        return say(`The series holds ${err.series.length} stacks (echoes, time points or localisers): choose one, then import again.`);
      }
      stackRow.hidden = true;
      held = null;
      const { dataset, upload } = await uploadMontage(montage, { title, description: '', labelsTitle: 'Segmentation' }, say);
      await ctx.reload();
      say(`${dataset.title} is imported (${upload.objects.length} files); grant it to the people who should read it.`, 1);
      document.body.dataset['uploaded'] = dataset.id;
    } catch (err) {
      say(`Not imported: ${failureReason(err, 'the import stopped unexpectedly')}.`);
    } finally {
      running = null;
      cancel.hidden = true;
      progress.hidden = true;
    }
  };

  const showSeries = async (study: StudyHit) => {
    stackRow.hidden = true;
    held = null;
    try {
      const list = await client().series(study.uid);
      seriesTable.tBodies[0]!.replaceChildren(...list.map((s, k) => seriesRow(s, k, () => void importSeries(study, s))));
      seriesTable.hidden = false;
      say(`${list.length} series in the study.`);
    } catch (err) {
      say(`The series could not be listed: ${failureReason(err, 'the PACS gave no answer this page understands')}.`);
    }
  };

  cancel.addEventListener('click', () => running?.abort());
  form.addEventListener('submit', (event) => {
    event.preventDefault();
    void (async () => {
      try {
        const found = await client().searchStudies({
          patientName: value('pacs-patient-name'),
          patientId: value('pacs-patient-id'),
          accession: value('pacs-accession'),
          dateFrom: dicomDate('pacs-from'),
          dateTo: dicomDate('pacs-to'),
          modality: value('pacs-modality').toUpperCase(),
        });
        studies.tBodies[0]!.replaceChildren(...found.map((s) => studyRow(s, () => void showSeries(s))));
        studies.hidden = false;
        seriesTable.hidden = true;
        say(found.length ? `${found.length} stud${found.length === 1 ? 'y' : 'ies'} found.` : 'No study matches.');
      } catch (err) {
        say(`The PACS could not be searched: ${failureReason(err, 'the PACS gave no answer this page understands')}.`);
      }
    })();
  });
}
