import { ApiFailure } from './api';

/** A mistake the page finds itself (two passwords that differ): shown as it is, nothing is sent. */
export class Refusal extends Error {
  override name = 'Refusal';
}

/** What a failure says at a form: the page's own refusal, the server's reason at the first of these fields, or its message. */
export function reasonOf(err: unknown, fields: readonly string[]): string {
  if (err instanceof Refusal) return err.message;
  if (err instanceof ApiFailure) return fields.map((f) => err.fields[f]).find(Boolean) ?? Object.values(err.fields)[0] ?? err.message;
  return 'The server could not be reached; try again.';
}

/**
 * Runs a form's action on submit, once at a time (a double submit does nothing more), with its
 * failure said at the form's alert: the one way the account pages handle their forms. The fields
 * are the form's own, in order, unless given.
 */
export function onSubmit(
  form: HTMLFormElement,
  error: HTMLElement,
  action: (data: FormData) => Promise<void>,
  fields?: readonly string[],
): void {
  let busy = false;
  form.addEventListener('submit', async (event) => {
    event.preventDefault();
    if (busy) return;
    busy = true;
    error.textContent = '';
    try {
      await action(new FormData(form));
    } catch (err) {
      error.textContent = reasonOf(err, fields ?? Array.from(form.elements, (e) => (e as HTMLInputElement).name).filter(Boolean));
    } finally {
      busy = false;
    }
  });
}

/** The same password twice, or a refusal. */
export function samePassword(
  data: FormData,
  first: string,
  again: string,
  words = 'The two passwords differ; type the same one twice.',
): string {
  const value = String(data.get(first) ?? '');
  if (value !== String(data.get(again) ?? '')) throw new Refusal(words);
  return value;
}
