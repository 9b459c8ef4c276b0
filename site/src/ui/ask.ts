/**
 * A modal question with one labelled field, for actions that need a word before they run: the
 * reason a feedback entry is removed, a dataset's title typed to confirm its removal. Resolves with
 * the text once `check` accepts it (its message is shown at the field otherwise), or null on Cancel
 * or Escape. The dialog is removed from the page when it closes.
 */
export interface AskOptions {
  title: string;
  text: string;
  label: string;
  /** The button that confirms, named for what it does ("Delete the entry"). */
  action: string;
  /** Why the value is not acceptable yet, or null when it is. */
  check: (value: string) => string | null;
  multiline?: boolean;
  /** What the field holds at first (the current label, say). */
  value?: string;
}

let counter = 0;

export function ask(options: AskOptions): Promise<string | null> {
  const id = `ask-${++counter}`;
  const dialog = document.createElement('dialog');
  dialog.className = 'ask';
  dialog.setAttribute('aria-labelledby', `${id}-title`);
  const heading = Object.assign(document.createElement('h2'), { id: `${id}-title`, textContent: options.title });
  const text = Object.assign(document.createElement('p'), { textContent: options.text });
  const form = document.createElement('form');
  const label = Object.assign(document.createElement('label'), { textContent: options.label });
  const field = document.createElement(options.multiline ? 'textarea' : 'input');
  field.name = 'value';
  field.autocomplete = 'off';
  field.value = options.value ?? '';
  label.append(' ', field);
  const error = Object.assign(document.createElement('p'), { className: 'error' });
  error.setAttribute('role', 'alert');
  const confirm = Object.assign(document.createElement('button'), { type: 'submit', textContent: options.action });
  const cancel = Object.assign(document.createElement('button'), { type: 'button', textContent: 'Cancel' });
  const buttons = Object.assign(document.createElement('p'), { className: 'buttons' });
  buttons.append(confirm, cancel);
  form.append(label, error, buttons);
  dialog.append(heading, text, form);
  document.body.append(dialog);
  return new Promise((resolve) => {
    let answer: string | null = null;
    form.addEventListener('submit', (event) => {
      event.preventDefault();
      const problem = options.check(field.value);
      if (problem) {
        error.textContent = problem;
        field.focus();
        return;
      }
      answer = field.value.trim();
      dialog.close();
    });
    cancel.addEventListener('click', () => dialog.close());
    dialog.addEventListener('close', () => {
      dialog.remove();
      resolve(answer);
    });
    dialog.showModal();
    field.focus();
  });
}
