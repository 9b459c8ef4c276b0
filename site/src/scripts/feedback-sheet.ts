import type { DatasetList } from '../../../contracts/api/datasets';
import type { FeedbackPage, FeedbackSummary } from '../../../contracts/api/feedback';
import type { SessionInfo } from '../../../contracts/api/session';
import { ask } from '../ui/ask';
import { joinRoom } from '../viewer/room';
import { api, ApiFailure } from '../ui/api';
import { download } from '../ui/download';
import { createRankChart } from '../feedback/feedback-charts';
import { createFeedbackFeed, type FeedbackEntry } from '../feedback/feedback-feed';
import { filterEntries, pageOf, sortEntries, type SortDirection, type SortKey } from '../feedback/feedback-sheet-model';
import { entryTime, textElement } from '../feedback/feedback-view';

const status = document.getElementById('sheet-status') as HTMLElement;
const table = document.getElementById('sheet') as HTMLTableElement;
const input = (id: string) => document.getElementById(id) as HTMLInputElement;

interface Column {
  key: SortKey | null;
  title: string;
  cell: (e: FeedbackEntry) => Node | string;
}

async function main(): Promise<void> {
  const id = new URLSearchParams(location.search).get('id');
  if (!id) throw new Error('No dataset was chosen. Go back to the list and pick one.');
  const [{ user }, { datasets }] = await Promise.all([api<SessionInfo>('GET', '/api/session'), api<DatasetList>('GET', '/api/datasets')]);
  const dataset = datasets.find((d) => d.id === id);
  if (!dataset) throw new ApiFailure(404, 'not_found', 'No such dataset.');
  document.title = `Feedback: ${dataset.title} · Tessera`;
  (document.getElementById('title') as HTMLElement).textContent = `Feedback: ${dataset.title}`;
  const viewerUrl = `/viewer/?id=${encodeURIComponent(id)}`;
  (document.getElementById('back') as HTMLAnchorElement).href = viewerUrl;
  const csv = document.getElementById('csv') as HTMLAnchorElement;
  csv.href = `/api/datasets/${encodeURIComponent(id)}/feedback.csv`;
  csv.download = `feedback-${id}.csv`;
  csv.hidden = false;

  const contact = user.role !== 'viewer';
  const admin = user.role === 'admin';
  const charts = {
    'line-chart': createRankChart(document.getElementById('line-chart') as HTMLCanvasElement, 'line'),
    'column-chart': createRankChart(document.getElementById('column-chart') as HTMLCanvasElement, 'bar'),
  };
  for (const button of document.querySelectorAll<HTMLButtonElement>('[data-export]')) {
    const name = button.dataset['export'] as keyof typeof charts;
    button.addEventListener('click', () => download(charts[name].png(), `feedback-${name}-${id}.png`));
  }

  let feed: ReturnType<typeof createFeedbackFeed> | null = null;
  const remove = async (entry: FeedbackEntry) => {
    const reason = await ask({
      title: 'Delete this feedback',
      text: `The feedback of ${entry.name} (${entryTime(entry)}) goes for everyone; this cannot be undone. The reason is kept in the audit log.`,
      label: 'Reason for deleting',
      action: 'Delete the entry',
      multiline: true,
      check: (value) => (value.trim().length < 3 ? 'Say why, in a few words.' : value.length > 500 ? 'At most 500 characters.' : null),
    });
    if (reason === null) return;
    try {
      await api('DELETE', `/api/datasets/${encodeURIComponent(id)}/feedback/${encodeURIComponent(entry.id)}`, { reason });
      status.textContent = `Deleted the feedback of ${entry.name}.`;
      await feed?.refresh();
    } catch (err) {
      status.textContent = `Not deleted: ${err instanceof ApiFailure ? err.message : 'the server could not be reached.'}`;
    }
  };
  const columns: Column[] = [
    { key: 'name', title: 'Name', cell: (e) => e.name },
    // The typed name is the reviewer's own word; the account is who actually submitted.
    { key: 'account', title: 'Account', cell: (e) => e.account ?? '(deleted account)' },
    ...(contact
      ? [
          { key: 'email', title: 'Email', cell: (e: FeedbackEntry) => e.email ?? '' } as Column,
          { key: 'phone', title: 'Phone', cell: (e: FeedbackEntry) => e.phone ?? '' } as Column,
        ]
      : []),
    { key: 'quality', title: 'Quality', cell: (e) => String(e.quality) },
    { key: 'feature', title: 'Features', cell: (e) => String(e.feature) },
    { key: 'comments', title: 'Comments', cell: (e) => textElement('span', e.comments, 'comment') },
    { key: 'createdAt', title: 'Time', cell: (e) => entryTime(e) },
    { key: null, title: 'Marks', cell: (e) => (e.marks.length ? `${e.marks.length} mark${e.marks.length === 1 ? '' : 's'} cited` : '') },
    {
      key: null,
      title: 'View',
      cell: (e) => {
        const link = document.createElement('a');
        // With the marks the entry cites, highlighted there.
        link.href = `${viewerUrl}${e.marks.length ? `&marks=${e.marks.map(encodeURIComponent).join(',')}` : ''}#${e.view}`;
        link.textContent = 'Open this view';
        link.setAttribute('aria-label', `Open this view of ${e.name}, ${entryTime(e)}`);
        return link;
      },
    },
    ...(admin
      ? [
          {
            key: null,
            title: 'Delete',
            cell: (e: FeedbackEntry) => {
              const button = document.createElement('button');
              button.type = 'button';
              button.textContent = 'Delete';
              button.setAttribute('aria-label', `Delete: the feedback of ${e.name}, ${entryTime(e)}`);
              button.addEventListener('click', () => void remove(e));
              return button;
            },
          } as Column,
        ]
      : []),
  ];

  let sort: { key: SortKey; direction: SortDirection } = { key: 'createdAt', direction: 'descending' };
  let entries: readonly FeedbackEntry[] = [];
  let page = 1;
  // ?rows=N picks the page size (a link can ask for all rows: ?rows=all).
  const asked = new URLSearchParams(location.search).get('rows');
  const size = document.getElementById('page-size') as HTMLSelectElement;
  if (asked) size.value = asked === 'all' ? 'all' : asked;
  if (!size.value) size.value = '100';
  const head = table.tHead!.rows[0]!;
  const renderHead = () => {
    head.replaceChildren(
      ...columns.map((column) => {
        const th = document.createElement('th');
        th.scope = 'col';
        if (!column.key) {
          th.textContent = column.title;
          return th;
        }
        const key = column.key;
        if (sort.key === key) th.setAttribute('aria-sort', sort.direction);
        const button = textElement('button', column.title);
        button.type = 'button';
        button.dataset['sort'] = key;
        button.addEventListener('click', () => {
          sort = { key, direction: sort.key === key && sort.direction === 'ascending' ? 'descending' : 'ascending' };
          render();
        });
        th.append(button);
        return th;
      }),
    );
  };
  const render = () => {
    renderHead();
    const minimum = (name: string) => (input(name).value === '' ? undefined : Number(input(name).value));
    const shown = sortEntries(
      filterEntries(entries, input('filter').value, { quality: minimum('min-quality'), feature: minimum('min-feature') }),
      sort.key,
      sort.direction,
    );
    // Only one page of rows is in the document: thousands of entries stay quick to draw and to read.
    const rows = (document.getElementById('page-size') as HTMLSelectElement).value;
    const at = pageOf(shown, page, rows === 'all' ? Math.max(1, shown.length) : Number(rows));
    page = at.page;
    (document.getElementById('page-info') as HTMLElement).textContent = `Page ${at.page} of ${at.pages}`;
    (document.getElementById('page-previous') as HTMLButtonElement).disabled = at.page <= 1;
    (document.getElementById('page-next') as HTMLButtonElement).disabled = at.page >= at.pages;
    table.tBodies[0]!.replaceChildren(
      ...at.items.map((e) => {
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
    (document.getElementById('shown') as HTMLElement).textContent = `${shown.length} of ${entries.length} entries shown`;
  };
  for (const name of ['filter', 'min-quality', 'min-feature']) {
    input(name).addEventListener('input', () => {
      page = 1;
      render();
    });
  }
  document.getElementById('page-previous')!.addEventListener('click', () => {
    page--;
    render();
  });
  document.getElementById('page-next')!.addEventListener('click', () => {
    page++;
    render();
  });
  document.getElementById('page-size')!.addEventListener('change', () => {
    page = 1;
    render();
  });

  const showSummary = async () => {
    const summary = await api<FeedbackSummary>('GET', `/api/datasets/${encodeURIComponent(id)}/feedback/summary`);
    const fmt = (n: number | null, digits = 1) => (n === null ? '–' : n.toFixed(digits));
    for (const rank of ['quality', 'feature'] as const) {
      const cells = document.querySelectorAll<HTMLTableCellElement>(`#summary tr[data-rank=${rank}] td`);
      const s = summary[rank];
      [String(summary.count), fmt(s.mean), fmt(s.sd), fmt(s.min, 0), fmt(s.max, 0)].forEach((text, i) => (cells[i]!.textContent = text));
    }
  };
  // The newest page first, so the table shows before everything is read (one page of rows needs
  // no more); not when every row is asked for, nor once the whole feed has arrived.
  let complete = false;
  if (size.value !== 'all') {
    const newest = await api<FeedbackPage>('GET', `/api/datasets/${encodeURIComponent(id)}/feedback?newest=${Number(size.value)}`);
    if (!complete) {
      entries = newest.entries;
      render();
      if (newest.more)
        (document.getElementById('shown') as HTMLElement).textContent =
          `The newest ${newest.entries.length} of ${newest.total} entries; reading the rest…`;
    }
  }
  performance.mark('sheet-first-rows');
  document.body.dataset['firstRows'] = 'true';
  feed = createFeedbackFeed(
    id,
    (next) => {
      complete = true;
      entries = next;
      render();
      charts['line-chart'].update(next);
      charts['column-chart'].update(next);
      void showSummary().catch(() => undefined);
      document.body.dataset['entries'] = String(next.length);
    },
    (message) => (status.textContent = message ?? ''),
  );
  await feed.refresh();
  // New and deleted entries arrive through the live room at once; the feed's polling stays as the fallback.
  const liveFeed = feed;
  joinRoom(id, {
    changed: (what) => void (what === 'feedback' ? liveFeed.refresh() : undefined),
    state: (_state, detail) => (document.getElementById('sheet-live')!.textContent = detail),
  });
  // Everything read and drawn (bench:sheet reads it, and 'sheet-first-rows' above).
  performance.mark('sheet-ready');
  document.body.dataset['sheetReady'] = 'true';
}

main().catch((err: unknown) => {
  status.textContent =
    err instanceof ApiFailure && err.status === 401
      ? 'Sign in first (on the start page).'
      : err instanceof ApiFailure && err.status === 404
        ? 'No such dataset, or it has not been shared with you.'
        : (err as Error).message;
  document.body.dataset['sheetReady'] = 'error';
});
