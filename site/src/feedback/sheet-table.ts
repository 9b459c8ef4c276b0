/**
 * The feedback sheet's table: its columns for the reader's rights (contact details for clinicians
 * and admins, a delete button for admins), the headings that sort, and one page of rows.
 */
import { button } from '../ui/dom';
import type { FeedbackEntry } from './feedback-feed';
import type { SortKey } from './feedback-sheet-model';
import { entryTime, textElement } from './feedback-view';
import type { SheetState } from './sheet-state';

export interface Column {
  key: SortKey | null;
  title: string;
  cell: (e: FeedbackEntry) => Node | string;
}

function viewLink(viewerUrl: string, e: FeedbackEntry): HTMLAnchorElement {
  const link = document.createElement('a');
  // With the marks the entry cites, highlighted there.
  link.href = `${viewerUrl}${e.marks.length ? `&marks=${e.marks.map(encodeURIComponent).join(',')}` : ''}#${e.view}`;
  link.textContent = 'Open this view';
  link.setAttribute('aria-label', `Open this view of ${e.name}, ${entryTime(e)}`);
  return link;
}

/** The sheet's columns: contact details only for those who may see them, deleting only for admins. */
export function sheetColumns(
  rights: { contact: boolean; admin: boolean },
  viewerUrl: string,
  remove: (e: FeedbackEntry) => void,
): Column[] {
  const contact: Column[] = [
    { key: 'email', title: 'Email', cell: (e) => e.email ?? '' },
    { key: 'phone', title: 'Phone', cell: (e) => e.phone ?? '' },
  ];
  return [
    { key: 'name', title: 'Name', cell: (e) => e.name },
    // The typed name is the reviewer's own word; the account is who actually submitted.
    { key: 'account', title: 'Account', cell: (e) => e.account ?? '(deleted account)' },
    ...(rights.contact ? contact : []),
    { key: 'quality', title: 'Quality', cell: (e) => String(e.quality) },
    { key: 'feature', title: 'Features', cell: (e) => String(e.feature) },
    { key: 'comments', title: 'Comments', cell: (e) => textElement('span', e.comments, 'comment') },
    { key: 'createdAt', title: 'Time', cell: (e) => entryTime(e) },
    { key: null, title: 'Marks', cell: (e) => (e.marks.length ? `${e.marks.length} mark${e.marks.length === 1 ? '' : 's'} cited` : '') },
    { key: null, title: 'View', cell: (e) => viewLink(viewerUrl, e) },
    ...(rights.admin
      ? [
          {
            key: null,
            title: 'Delete',
            cell: (e: FeedbackEntry) => button('Delete', `Delete: the feedback of ${e.name}, ${entryTime(e)}`, () => remove(e)),
          },
        ]
      : []),
  ];
}

/** The headings: sortable columns are buttons, the sorted one says its direction. */
export function renderHead(head: HTMLTableRowElement, columns: Column[], sort: SheetState['sort'], onSort: (key: SortKey) => void): void {
  head.replaceChildren(
    ...columns.map((column) => {
      const th = document.createElement('th');
      th.scope = 'col';
      const key = column.key;
      if (!key) {
        th.textContent = column.title;
        return th;
      }
      if (sort.key === key) th.setAttribute('aria-sort', sort.direction);
      const button = textElement('button', column.title);
      button.type = 'button';
      button.dataset['sort'] = key;
      button.addEventListener('click', () => onSort(key));
      th.append(button);
      return th;
    }),
  );
}

/** One page of rows. */
export function renderRows(body: HTMLTableSectionElement, columns: Column[], rows: readonly FeedbackEntry[]): void {
  body.replaceChildren(
    ...rows.map((e) => {
      const row = document.createElement('tr');
      row.dataset['entry'] = e.id;
      for (const column of columns) {
        const td = document.createElement('td');
        td.append(column.cell(e));
        row.append(td);
      }
      return row;
    }),
  );
}
