import type { z } from 'zod';
import type { AdminDatasetAnswer } from '../../../contracts/api/admin';
import type { StartedUploadAnswer } from '../../../contracts/api/uploads';
import { UPLOAD_TICKET_HEADER } from '../../../contracts/uploads';
import { InputError } from '../../../converter/errors';
import { convertLocally, LocalStudyError, SeriesChoice, seriesLabel, type LocalMontage } from '../local/convert';
import type { PickedFile } from '../local/messages';
import { chosenLabels, fromInput } from '../local/picked-files';
import { api, ApiFailure } from '../ui/api';
import type { AdminContext } from './context';
import { byId } from '../ui/dom';
import { bytes } from './format';
import { retryable, sendAll, SendError } from './upload-model';

/** Sends one object of an upload: its bytes as image/png, with the upload's ticket. */
async function putObject(uploadId: string, ticket: string, name: string, blob: Blob): Promise<void> {
  let response: Response;
  try {
    // A label page's name is a path (labels/<id>/page-000.png): each part encoded, the slashes kept.
    const path = name.split('/').map(encodeURIComponent).join('/');
    response = await fetch(`/api/admin/uploads/${encodeURIComponent(uploadId)}/objects/${path}`, {
      method: 'PUT',
      headers: { 'Content-Type': 'image/png', [UPLOAD_TICKET_HEADER]: ticket, Accept: 'application/json' },
      body: blob,
      credentials: 'same-origin',
    });
  } catch {
    throw new SendError(`${name} could not be sent (the connection failed)`, true);
  }
  if (response.ok) return;
  const data = (await response.json().catch(() => ({}))) as { error?: { message?: string } };
  throw new SendError(`${name}: ${data.error?.message ?? `the server answered ${response.status}`}`, retryable(response.status));
}

/** The local file a named object of the upload is: a label page `labels/<id>/…` is the k-th segmentation's `labels/<k+1>/…`. */
export function localFileName(name: string, segmentations: Array<{ id: string }>): string {
  const match = /^labels\/([0-9a-f]{24})\/(.+)$/.exec(name);
  if (!match) return name;
  const k = segmentations.findIndex((s) => s.id === match[1]);
  return k < 0 ? name : `labels/${k + 1}/${match[2]}`;
}

/** Starts (or resumes) the upload of a converted study and its segmentation, sends what the Worker lacks, and completes it. */
export async function uploadMontage(
  montage: LocalMontage,
  text: { title: string; description: string; labelsTitle: string },
  say: (text: string, fraction?: number) => void,
) {
  const { upload, ticket, total } = await sendMontage(montage, text, say);
  const { dataset } = await api<z.infer<typeof AdminDatasetAnswer>>(
    'POST',
    `/api/admin/uploads/${encodeURIComponent(upload.id)}/complete`,
    {},
    { [UPLOAD_TICKET_HEADER]: ticket },
  );
  return { dataset, upload, total };
}

/**
 * What went wrong, in the words of whoever said (the server's refusal, a send that failed, the
 * converter or the DICOMweb client about the input); anything else is `fallback`, never an
 * internal message.
 */
export function failureReason(err: unknown, fallback = 'the upload stopped unexpectedly'): string {
  const reason =
    err instanceof ApiFailure
      ? (err.fields['manifest'] ?? Object.values(err.fields)[0] ?? err.message)
      : err instanceof SendError || err instanceof LocalStudyError || err instanceof InputError
        ? err.message
        : fallback;
  return reason.replace(/\.$/, '');
}

/** Starts (or resumes) the upload of a converted study and its segmentation, and sends what the Worker lacks. */
async function sendMontage(
  montage: LocalMontage,
  text: { title: string; description: string; labelsTitle: string },
  say: (text: string, fraction?: number) => void,
) {
  const started = await api<z.infer<typeof StartedUploadAnswer>>('POST', '/api/admin/uploads', {
    title: text.title,
    description: text.description,
    manifest: montage.manifest,
    segmentations: montage.segmentations.map((manifest) => ({ title: text.labelsTitle, manifest })),
  });
  const { upload, ticket } = started;
  const missing = upload.objects.filter((o) => !o.verified).map((o) => o.name);
  const total = upload.objects.reduce((n, o) => n + o.bytes, 0);
  if (started.resumed)
    say(
      `Resuming an earlier upload of this study: ${upload.objects.length - missing.length} of ${upload.objects.length} files were already there.`,
    );
  await sendAll(missing, (name) => putObject(upload.id, ticket, name, montage.files.get(localFileName(name, upload.segmentations))!), {
    onSent: (_, sent, of) =>
      say(`Uploading: ${sent} of ${of} file${of === 1 ? '' : 's'} sent (${bytes(total)} in all)`, 0.5 + (0.5 * sent) / of),
  });
  return { upload, ticket, total };
}

/**
 * The admin page's "Upload a study": the study is converted in this browser (the CLI's core, in
 * a worker), then its montage is uploaded object by object and the dataset made once all are
 * verified. Sending the same study again after a reload or a failure resumes the upload: the
 * conversion gives the same bytes, so the Worker knows the manifest and asks only for what it lacks.
 */
export function mountUpload(ctx: AdminContext): void {
  const form = byId<HTMLFormElement>('upload-form');
  const files = byId<HTMLInputElement>('upload-files');
  const folder = byId<HTMLInputElement>('upload-folder');
  const seriesRow = byId('upload-series-row');
  const series = byId<HTMLSelectElement>('upload-series');
  const status = byId('upload-status');
  const progress = byId<HTMLProgressElement>('upload-progress');
  const submit = form.querySelector<HTMLButtonElement>('button[type="submit"]')!;
  const labelsInput = byId<HTMLInputElement>('upload-labels');
  const namesInput = byId<HTMLInputElement>('upload-label-names');
  folder.webkitdirectory = true;
  let picked: { name: string; files: PickedFile[] } | null = null;
  const choose = (input: HTMLInputElement, other: HTMLInputElement) => {
    input.addEventListener('change', () => {
      picked = input.files?.length ? fromInput(input.files) : null;
      other.value = '';
      seriesRow.hidden = true;
      series.replaceChildren();
      status.textContent = picked ? `${picked.name} chosen (${picked.files.length} file${picked.files.length === 1 ? '' : 's'}).` : '';
    });
  };
  choose(files, folder);
  choose(folder, files);
  const say = (text: string, fraction?: number) => {
    status.textContent = text;
    if (fraction !== undefined) progress.value = fraction;
  };
  form.addEventListener('submit', (event) => {
    event.preventDefault();
    if (submit.disabled) return;
    const title = (form.elements.namedItem('title') as HTMLInputElement).value.trim();
    const description = (form.elements.namedItem('description') as HTMLTextAreaElement).value;
    const labelsTitle = (form.elements.namedItem('labels-title') as HTMLInputElement).value.trim() || 'Segmentation';
    if (!title) return say('Give the study a title first.');
    if (!picked) return say('Choose the study: its files, or a folder of DICOM files.');
    const choice = picked;
    submit.disabled = true;
    progress.hidden = false;
    progress.value = 0;
    void (async () => {
      try {
        let montage: LocalMontage;
        try {
          const labels = await chosenLabels(labelsInput, namesInput);
          montage = await convertLocally(
            {
              name: choice.name,
              files: choice.files,
              ...(seriesRow.hidden || !series.value ? {} : { series: series.value }),
              ...(labels ? { labels } : {}),
            },
            {
              onRead: (b, total) => say(`Converting: read ${bytes(b)} of ${bytes(total)}`, total ? (0.3 * b) / total : 0),
              onSlices: (done, total) => say(`Converting: slice ${done} of ${total}`, 0.3 + (0.2 * done) / total),
            },
          );
        } catch (err) {
          if (err instanceof SeriesChoice) {
            series.replaceChildren(...err.series.map((s) => new Option(seriesLabel(s), String(s.index))));
            seriesRow.hidden = false;
            return say(`${choice.name} holds ${err.series.length} series: choose one, then upload again.`);
          }
          if (err instanceof LocalStudyError) return say(`Not uploaded: ${err.message}.`);
          throw err;
        }
        const { dataset, upload, total } = await uploadMontage(montage, { title, description, labelsTitle }, say);
        form.reset();
        picked = null;
        seriesRow.hidden = true;
        await ctx.reload();
        say(
          `${dataset.title} is uploaded (${upload.objects.length} files, ${bytes(total)}${upload.segmentations.length ? `, with the segmentation "${labelsTitle}"` : ''}); grant it to the people who should read it.`,
          1,
        );
        document.body.dataset['uploaded'] = dataset.id;
      } catch (err) {
        // What went wrong, in the server's words; whatever arrived is kept for the next try.
        say(`Not uploaded: ${failureReason(err)}. Upload the same study again to resume.`);
      } finally {
        submit.disabled = false;
        progress.hidden = true;
      }
    })();
  });
}
