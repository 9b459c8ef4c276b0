import type { DatasetList } from '../../../contracts/api/datasets';
import type { SegmentationNames, VerdictList } from '../../../contracts/api/verdicts';
import type { FeedbackPage, FeedbackSummary } from '../../../contracts/api/feedback';
import type { SessionInfo } from '../../../contracts/api/session';
import { createRankChart } from '../feedback/feedback-charts';
import { renderReviews, reviewRows } from '../feedback/segment-reviews';
import { createFeedbackFeed, type FeedbackEntry } from '../feedback/feedback-feed';
import { entryTime } from '../feedback/feedback-view';
import { initialSheetState, refine, sheetView, summaryCells, toggleSort, type SheetState } from '../feedback/sheet-state';
import { renderHead, renderRows, sheetColumns } from '../feedback/sheet-table';
import { api, ApiFailure } from '../ui/api';
import { ask } from '../ui/ask';
import { byId } from '../ui/dom';
import { download } from '../ui/download';
import { joinRoom } from '../viewer/room';

const status = byId('sheet-status');
const table = byId<HTMLTableElement>('sheet');
const input = (id: string) => byId<HTMLInputElement>(id);

/** Asks an admin why, then deletes an entry for everyone (audited); true when it went. */
async function removeEntry(id: string, entry: FeedbackEntry): Promise<boolean> {
  const reason = await ask({
    title: 'Delete this feedback',
    text: `The feedback of ${entry.name} (${entryTime(entry)}) goes for everyone; this cannot be undone. The reason is kept in the audit log.`,
    label: 'Reason for deleting',
    action: 'Delete the entry',
    multiline: true,
    check: (value) => (value.trim().length < 3 ? 'Say why, in a few words.' : value.length > 500 ? 'At most 500 characters.' : null),
  });
  if (reason === null) return false;
  try {
    await api('DELETE', `/api/datasets/${encodeURIComponent(id)}/feedback/${encodeURIComponent(entry.id)}`, { reason });
    status.textContent = `Deleted the feedback of ${entry.name}.`;
    return true;
  } catch (err) {
    status.textContent = `Not deleted: ${err instanceof ApiFailure ? err.message : 'the server could not be reached.'}`;
    return false;
  }
}

/** The dataset's title, the way back to its viewer and the CSV download. */
function showDataset(id: string, title: string): string {
  document.title = `Feedback: ${title} · Tessera`;
  byId('title').textContent = `Feedback: ${title}`;
  const viewerUrl = `/viewer/?id=${encodeURIComponent(id)}`;
  byId<HTMLAnchorElement>('back').href = viewerUrl;
  const csv = byId<HTMLAnchorElement>('csv');
  csv.href = `/api/datasets/${encodeURIComponent(id)}/feedback.csv`;
  csv.download = `feedback-${id}.csv`;
  csv.hidden = false;
  return viewerUrl;
}

/** The two charts, each with its PNG export. */
function mountCharts(id: string) {
  const charts = {
    'line-chart': createRankChart(byId<HTMLCanvasElement>('line-chart'), 'line'),
    'column-chart': createRankChart(byId<HTMLCanvasElement>('column-chart'), 'bar'),
  };
  for (const button of document.querySelectorAll<HTMLButtonElement>('[data-export]')) {
    const name = button.dataset['export'] as keyof typeof charts;
    button.addEventListener('click', () => download(charts[name].png(), `feedback-${name}-${id}.png`));
  }
  return {
    update(entries: readonly FeedbackEntry[]) {
      for (const chart of Object.values(charts)) chart.update(entries);
    },
  };
}

/** The segment reviews, when the study has segmentations: drawn now and again as verdicts change. */
async function mountReviews(id: string): Promise<(() => Promise<void>) | null> {
  const { segmentations } = await api<SegmentationNames>('GET', `/api/datasets/${encodeURIComponent(id)}/segmentations`);
  if (segmentations.length === 0) return null;
  byId('segment-reviews').hidden = false;
  const csv = byId<HTMLAnchorElement>('verdicts-csv');
  csv.href = `/api/datasets/${encodeURIComponent(id)}/verdicts.csv`;
  csv.download = `verdicts-${id}.csv`;
  const refresh = async () => {
    const { verdicts } = await api<VerdictList>('GET', `/api/datasets/${encodeURIComponent(id)}/verdicts`);
    renderReviews(byId<HTMLTableElement>('reviews').tBodies[0]!, id, reviewRows(segmentations, verdicts));
  };
  await refresh();
  return refresh;
}

async function showSummary(id: string): Promise<void> {
  const summary = await api<FeedbackSummary>('GET', `/api/datasets/${encodeURIComponent(id)}/feedback/summary`);
  for (const rank of ['quality', 'feature'] as const) {
    const cells = document.querySelectorAll<HTMLTableCellElement>(`#summary tr[data-rank=${rank}] td`);
    summaryCells(summary, rank).forEach((text, i) => (cells[i]!.textContent = text));
  }
}

/** Binds the filter, the minimum ranks, the page size and the page buttons to the state. */
function bindSheetControls(change: (next: (state: SheetState) => SheetState) => void): void {
  const minimum = (name: string) => (input(name).value === '' ? undefined : Number(input(name).value));
  for (const name of ['filter', 'min-quality', 'min-feature']) {
    input(name).addEventListener('input', () =>
      change((s) =>
        refine(s, { filter: input('filter').value, minimum: { quality: minimum('min-quality'), feature: minimum('min-feature') } }),
      ),
    );
  }
  byId('page-previous').addEventListener('click', () => change((s) => ({ ...s, page: s.page - 1 })));
  byId('page-next').addEventListener('click', () => change((s) => ({ ...s, page: s.page + 1 })));
  const size = byId<HTMLSelectElement>('page-size');
  size.addEventListener('change', () => change((s) => refine(s, { pageSize: size.value === 'all' ? 'all' : Number(size.value) })));
}

async function main(): Promise<void> {
  const id = new URLSearchParams(location.search).get('id');
  if (!id) throw new Error('No dataset was chosen. Go back to the list and pick one.');
  const [{ user }, { datasets }] = await Promise.all([api<SessionInfo>('GET', '/api/session'), api<DatasetList>('GET', '/api/datasets')]);
  const dataset = datasets.find((d) => d.id === id);
  if (!dataset) throw new ApiFailure(404, 'not_found', 'No such dataset.');
  const viewerUrl = showDataset(id, dataset.title);
  const charts = mountCharts(id);
  const rights = { contact: user.role !== 'viewer', admin: user.role === 'admin' };
  // Made once the first rows are shown; a deletion before then is read with the rest.
  let feed: ReturnType<typeof createFeedbackFeed> | null = null;
  const columns = sheetColumns(rights, viewerUrl, async (entry) => {
    if (await removeEntry(id, entry)) await feed?.refresh();
  });

  // ?rows=N picks the page size (a link can ask for all rows: ?rows=all).
  let state = initialSheetState(new URLSearchParams(location.search).get('rows'));
  byId<HTMLSelectElement>('page-size').value = String(state.pageSize);
  let entries: readonly FeedbackEntry[] = [];
  const render = () => {
    renderHead(table.tHead!.rows[0]!, columns, state.sort, (key) => change((s) => toggleSort(s, key)));
    // Only one page of rows is in the document: thousands of entries stay quick to draw and to read.
    const view = sheetView(entries, state);
    state = { ...state, page: view.page };
    byId('page-info').textContent = `Page ${view.page} of ${view.pages}`;
    byId<HTMLButtonElement>('page-previous').disabled = view.page <= 1;
    byId<HTMLButtonElement>('page-next').disabled = view.page >= view.pages;
    renderRows(table.tBodies[0]!, columns, view.rows);
    byId('shown').textContent = `${view.shown} of ${view.total} entries shown`;
  };
  const change = (next: (s: SheetState) => SheetState) => {
    state = next(state);
    render();
  };
  bindSheetControls(change);

  // The newest page first, so the table shows before everything is read (one page of rows needs
  // no more); not when every row is asked for, nor once the whole feed has arrived.
  let complete = false;
  if (state.pageSize !== 'all') {
    const newest = await api<FeedbackPage>('GET', `/api/datasets/${encodeURIComponent(id)}/feedback?newest=${state.pageSize}`);
    if (!complete) {
      entries = newest.entries;
      render();
      if (newest.more) byId('shown').textContent = `The newest ${newest.entries.length} of ${newest.total} entries; reading the rest…`;
    }
  }
  performance.mark('sheet-first-rows');
  document.body.dataset['firstRows'] = 'true';
  const live = createFeedbackFeed(
    id,
    (next) => {
      complete = true;
      entries = next;
      render();
      charts.update(next);
      void showSummary(id).catch(() => undefined);
      document.body.dataset['entries'] = String(next.length);
    },
    (message) => (status.textContent = message ?? ''),
  );
  feed = live;
  await live.refresh();
  const reviews = await mountReviews(id).catch(() => null);
  // New and deleted entries arrive through the live room at once; the feed's polling stays as the fallback.
  joinRoom(id, {
    changed: (what) => void (what === 'feedback' ? live.refresh() : what === 'verdicts' ? reviews?.().catch(() => undefined) : undefined),
    state: (_state, detail) => (byId('sheet-live').textContent = detail),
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
