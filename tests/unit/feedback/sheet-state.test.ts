import { describe, expect, it } from 'vitest';
import type { FeedbackEntry } from '../../../site/src/feedback/feedback-feed';
import { initialSheetState, refine, sheetView, summaryCells, toggleSort } from '../../../site/src/feedback/sheet-state';

const entry = (seq: number, name: string, quality: number): FeedbackEntry => ({
  id: `e${seq}`,
  seq,
  name,
  account: `acct-${seq}`,
  quality,
  feature: 50,
  comments: seq % 2 ? 'bone' : 'soft tissue',
  view: '',
  marks: [],
  createdAt: 1000 + seq,
  mine: false,
});
const entries = Array.from({ length: 120 }, (_, i) => entry(i + 1, `Reader ${i + 1}`, ((i * 7) % 100) + 1));

describe('the feedback sheet’s state', () => {
  it('opens newest first at 100 rows, or at the size a link asks for (50, 100, 500 or all; anything else is 100)', () => {
    expect(initialSheetState(null)).toEqual({
      sort: { key: 'createdAt', direction: 'descending' },
      filter: '',
      minimum: {},
      pageSize: 100,
      page: 1,
    });
    expect(initialSheetState('all').pageSize).toBe('all');
    expect(initialSheetState('500').pageSize).toBe(500);
    expect(initialSheetState('7').pageSize).toBe(100);
    expect(initialSheetState('lots').pageSize).toBe(100);
  });

  it('shows one page of the sorted entries, and clamps the page to those there are', () => {
    const first = sheetView(entries, initialSheetState(null));
    expect(first.rows).toHaveLength(100);
    expect(first.rows[0]!.seq).toBe(120);
    expect([first.page, first.pages, first.shown, first.total]).toEqual([1, 2, 120, 120]);
    const beyond = sheetView(entries, { ...initialSheetState(null), page: 9 });
    expect([beyond.page, beyond.rows.length, beyond.rows.at(-1)!.seq]).toEqual([2, 20, 1]);
    expect(sheetView(entries, initialSheetState('all')).rows).toHaveLength(120);
    expect(sheetView([], initialSheetState('all'))).toMatchObject({ rows: [], page: 1, pages: 1 });
  });

  it('sorts ascending on the first click of a heading and the other way on the next', () => {
    const byName = toggleSort(initialSheetState(null), 'quality');
    expect(byName.sort).toEqual({ key: 'quality', direction: 'ascending' });
    expect(toggleSort(byName, 'quality').sort.direction).toBe('descending');
    expect(toggleSort(toggleSort(byName, 'quality'), 'quality').sort.direction).toBe('ascending');
    const rows = sheetView(entries, byName).rows;
    expect(rows.every((r, i) => i === 0 || rows[i - 1]!.quality <= r.quality)).toBe(true);
  });

  it('a filter, a minimum rank or a page size goes back to the first page', () => {
    const later = { ...initialSheetState('50'), page: 3 };
    const filtered = refine(later, { filter: 'bone', minimum: { quality: 50 } });
    expect(filtered.page).toBe(1);
    const view = sheetView(entries, filtered);
    expect(view.shown).toBe(entries.filter((e) => e.comments === 'bone' && e.quality >= 50).length);
    expect(view.rows.every((r) => r.comments === 'bone' && r.quality >= 50)).toBe(true);
    expect(refine(later, { pageSize: 'all' })).toMatchObject({ page: 1, pageSize: 'all' });
  });

  it('says the summary with one decimal, whole minimum and maximum, and a dash where there is none', () => {
    const summary = {
      count: 3,
      quality: { mean: 61.333, sd: 4.5, min: 55, max: 70 },
      feature: { mean: null, sd: null, min: null, max: null },
    };
    expect(summaryCells(summary, 'quality')).toEqual(['3', '61.3', '4.5', '55', '70']);
    expect(summaryCells(summary, 'feature')).toEqual(['3', '–', '–', '–', '–']);
  });
});
