import type { FeedbackEntry } from './feedback-feed';

/** An entry's time as the reader's locale writes it (stored in UTC). */
export function entryTime(entry: Pick<FeedbackEntry, 'createdAt'>): string {
  return new Date(entry.createdAt).toLocaleString(undefined, { dateStyle: 'medium', timeStyle: 'short' });
}

/** Text into an element: comments are shown as typed, never parsed as HTML. */
export function textElement<K extends keyof HTMLElementTagNameMap>(tag: K, text: string, className?: string): HTMLElementTagNameMap[K] {
  const node = document.createElement(tag);
  node.textContent = text;
  if (className) node.className = className;
  return node;
}

/** A list of entries (the viewer's panel): name and submitting account, ranks, time, comments, and one action each. */
export function renderEntryList(list: HTMLElement, entries: readonly FeedbackEntry[], action: (entry: FeedbackEntry) => HTMLElement): void {
  list.replaceChildren(
    ...(entries.length === 0
      ? [textElement('li', 'No feedback yet.', 'meta')]
      : entries.map((entry) => {
          const item = document.createElement('li');
          item.dataset['entry'] = entry.id;
          const head = textElement(
            'p',
            `${entry.name} (account ${entry.account ?? 'deleted'}) · quality ${entry.quality} · features ${entry.feature} · ${entryTime(entry)}`,
            'meta',
          );
          item.append(head, textElement('p', entry.comments || '(no comments)', 'comment'), action(entry));
          return item;
        })),
  );
}
