/**
 * The feedback sheet's state as a pure model: the sort, the filter, the page size and the page,
 * and what they show of the entries. The sheet's DOM (sheet-table.ts, feedback-sheet.ts) draws it.
 */
import type { FeedbackSummary } from '../../../contracts/api/feedback';
import type { FeedbackEntry } from './feedback-feed';
import { filterEntries, pageOf, sortEntries, type SortDirection, type SortKey } from './feedback-sheet-model';

export interface SheetState {
  sort: { key: SortKey; direction: SortDirection };
  /** Every word must appear in the name, account, email, phone or comments. */
  filter: string;
  /** The lowest ranks shown (undefined: any). */
  minimum: { quality?: number | undefined; feature?: number | undefined };
  /** Rows a page, or every row. */
  pageSize: number | 'all';
  /** 1-based; clamped to the pages there are when shown. */
  page: number;
}

/** The page sizes the sheet offers; a link's `?rows=` picks one of them or `all`. */
export const PAGE_SIZES = [50, 100, 500] as const;

/** The sheet as it opens: newest first, 100 rows a page unless the link asks for another size. */
export function initialSheetState(askedRows: string | null): SheetState {
  const asked = askedRows === 'all' ? 'all' : Number(askedRows);
  const pageSize = asked === 'all' || (PAGE_SIZES as readonly number[]).includes(asked) ? asked : 100;
  return { sort: { key: 'createdAt', direction: 'descending' }, filter: '', minimum: {}, pageSize, page: 1 };
}

/** A click on a column's heading: ascending first, then the other way. */
export function toggleSort(state: SheetState, key: SortKey): SheetState {
  const direction = state.sort.key === key && state.sort.direction === 'ascending' ? 'descending' : 'ascending';
  return { ...state, sort: { key, direction } };
}

/** A new filter, minimum or page size goes back to the first page. */
export function refine(state: SheetState, change: Partial<Pick<SheetState, 'filter' | 'minimum' | 'pageSize'>>): SheetState {
  return { ...state, ...change, page: 1 };
}

export interface SheetView {
  /** The entries of this page, in order. */
  rows: FeedbackEntry[];
  page: number;
  pages: number;
  /** Entries that pass the filter, of all entries. */
  shown: number;
  total: number;
}

/** What the sheet shows of these entries in this state (the page clamped to those there are). */
export function sheetView(entries: readonly FeedbackEntry[], state: SheetState): SheetView {
  const passing = sortEntries(filterEntries(entries, state.filter, state.minimum), state.sort.key, state.sort.direction);
  const size = state.pageSize === 'all' ? Math.max(1, passing.length) : state.pageSize;
  const at = pageOf(passing, state.page, size);
  return { rows: at.items, page: at.page, pages: at.pages, shown: passing.length, total: entries.length };
}

/** The summary table's cells for a rank: count, mean, standard deviation, minimum, maximum ('–' where there is none). */
export function summaryCells(summary: FeedbackSummary, rank: 'quality' | 'feature'): string[] {
  const fmt = (n: number | null, digits = 1) => (n === null ? '–' : n.toFixed(digits));
  const s = summary[rank];
  return [String(summary.count), fmt(s.mean), fmt(s.sd), fmt(s.min, 0), fmt(s.max, 0)];
}
