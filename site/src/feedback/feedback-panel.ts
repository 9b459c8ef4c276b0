import type { FeedbackInput } from '../../../contracts/api/feedback';
import type { SessionInfo } from '../../../contracts/api/session';
import { api, ApiFailure } from '../ui/api';
import { createFeedbackFeed, type FeedbackEntry } from './feedback-feed';
import { entryTime, renderEntryList } from './feedback-view';
import { ViewStateError } from '../../../contracts/view-state';

export interface FeedbackPanelOptions {
  datasetId: string;
  /** The view as it is now (serialised view state): stored with the entry. */
  viewState: () => string;
  /** Shows a stored view in this viewer, with the marks the entry cites highlighted. */
  openView: (view: string, marks: readonly string[]) => void;
}

const FIELDS = ['name', 'email', 'phone', 'quality', 'feature', 'comments'] as const;
type Field = (typeof FIELDS)[number];

/**
 * The viewer's feedback panel: the form (prefilled from the profile, ranks as slider plus number,
 * one idempotency key per entry so a double click or a retry never makes two rows, errors at their
 * field) and the dataset's latest entries, live, each able to open its view here.
 */
export async function mountFeedbackPanel(
  root: HTMLElement,
  options: FeedbackPanelOptions,
): Promise<{ refresh(): Promise<void>; setCitable(marks: ReadonlyArray<{ id: string; text: string }>): void }> {
  const form = root.querySelector('form') as HTMLFormElement;
  const result = root.querySelector('[data-result]') as HTMLElement;
  const submit = form.querySelector('button[type=submit]') as HTMLButtonElement;
  const control = (field: Field) => form.elements.namedItem(field) as HTMLInputElement | HTMLTextAreaElement;
  const me = await api<SessionInfo>('GET', '/api/session');
  const canSubmit = me.user.role !== 'viewer';
  form.hidden = !canSubmit;
  (root.querySelector('[data-viewer-note]') as HTMLElement).hidden = canSubmit;

  const prefill = () => {
    control('name').value = me.user.name;
    control('email').value = me.user.email;
    control('phone').value = me.user.phone;
    control('comments').value = '';
    for (const box of form.querySelectorAll<HTMLInputElement>('input[name=cite]')) box.checked = false;
    for (const rank of ['quality', 'feature'] as const) {
      control(rank).value = '50';
      (form.elements.namedItem(`${rank}-slider`) as HTMLInputElement).value = '50';
    }
  };
  // Slider and number field show the same rank.
  for (const rank of ['quality', 'feature'] as const) {
    const slider = form.elements.namedItem(`${rank}-slider`) as HTMLInputElement;
    slider.addEventListener('input', () => (control(rank).value = slider.value));
    control(rank).addEventListener('input', () => (slider.value = control(rank).value));
  }
  const showErrors = (fields: Partial<Record<string, string>>) => {
    for (const field of FIELDS) {
      const message = fields[field];
      const slot = form.querySelector(`[data-error-for=${field}]`) as HTMLElement;
      slot.textContent = message ?? '';
      if (message) control(field).setAttribute('aria-invalid', 'true');
      else control(field).removeAttribute('aria-invalid');
    }
  };

  // One key per entry: kept across retries of the same entry, new after a success or a conflict.
  let key = crypto.randomUUID();
  let sending = false;
  const say = (text: string, state: 'success' | 'error' | 'busy') => {
    result.textContent = text;
    result.dataset['state'] = state;
  };
  form.addEventListener('submit', async (event) => {
    event.preventDefault();
    if (sending) return;
    sending = true;
    submit.disabled = true;
    say('Sending…', 'busy');
    try {
      const body: FeedbackInput = {
        name: control('name').value,
        email: control('email').value,
        phone: control('phone').value,
        quality: Number(control('quality').value),
        feature: Number(control('feature').value),
        comments: control('comments').value,
        marks: [...form.querySelectorAll<HTMLInputElement>('input[name=cite]:checked')].map((box) => box.value),
        view: options.viewState(),
      };
      await api('POST', `/api/datasets/${encodeURIComponent(options.datasetId)}/feedback`, body, { 'Idempotency-Key': key });
      showErrors({});
      key = crypto.randomUUID();
      prefill();
      say('Success: your feedback was saved.', 'success');
      void feed.refresh();
    } catch (err) {
      if (err instanceof ApiFailure) {
        showErrors(err.fields);
        if (err.code === 'idempotency_conflict') key = crypto.randomUUID();
        const fieldCount = Object.keys(err.fields).length;
        say(
          fieldCount
            ? `Not saved: ${fieldCount === 1 ? 'one field needs' : `${fieldCount} fields need`} attention.`
            : `Not saved: ${err.message}`,
          'error',
        );
      } else if (err instanceof ViewStateError) {
        say(`Not saved: this view cannot be stored (${err.message}).`, 'error');
      } else {
        // Network failure: nothing is known to be saved; the same key makes a retry safe.
        say('Not saved: the server could not be reached. Submit again to retry (it will not be saved twice).', 'error');
      }
    } finally {
      sending = false;
      submit.disabled = false;
    }
  });
  prefill();

  const list = root.querySelector('[data-entries]') as HTMLElement;
  const live = root.querySelector('[data-live]') as HTMLElement;
  const feed = createFeedbackFeed(
    options.datasetId,
    (entries: readonly FeedbackEntry[]) => {
      renderEntryList(list, [...entries].reverse().slice(0, 20), (entry) => {
        const open = document.createElement('button');
        open.type = 'button';
        open.textContent = 'Open this view';
        open.setAttribute('aria-label', `Open this view of ${entry.name}, ${entryTime(entry)}`);
        open.addEventListener('click', () => options.openView(entry.view, entry.marks));
        return open;
      });
      root.dataset['entries'] = String(entries.length);
    },
    (message) => (live.textContent = message ?? ''),
  );
  const cite = root.querySelector('[data-cite]') as HTMLElement;
  return {
    refresh: () => feed.refresh(),
    // The marks a new entry may cite: this study's, kept current by the marks panel (the choice stays).
    setCitable(marks) {
      const chosen = new Set([...cite.querySelectorAll<HTMLInputElement>('input:checked')].map((b) => b.value));
      cite.replaceChildren(
        ...marks.map((m) => {
          const label = document.createElement('label');
          label.className = 'inline';
          const box = Object.assign(document.createElement('input'), {
            type: 'checkbox',
            name: 'cite',
            value: m.id,
            checked: chosen.has(m.id),
          });
          label.append(box, ` ${m.text}`);
          return label;
        }),
      );
      (cite.closest('fieldset') as HTMLElement).hidden = marks.length === 0;
    },
  };
}
