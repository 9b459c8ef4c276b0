import { describe, expect, it } from 'vitest';
import type { FeedbackEntry } from '../../../site/src/feedback/feedback-feed';
import {
  chartSeries,
  filterEntries,
  movingMeans,
  pageOf,
  rankHistogram,
  sortEntries,
} from '../../../site/src/feedback/feedback-sheet-model';

const entry = (seq: number, name: string, quality: number, feature: number, comments = ''): FeedbackEntry => ({
  id: `e${seq}`,
  seq,
  name,
  account: `acct-${seq}`,
  quality,
  feature,
  comments,
  view: '',
  marks: [],
  createdAt: 1000 + seq,
  mine: false,
});
const entries = [
  entry(1, 'Dr Zhao', 70, 20, 'Sharp bone edges'),
  entry(2, 'dr adams', 9, 95, 'Noisy soft tissue'),
  entry(3, 'Dr Émile', 70, 50),
  entry(4, 'Dr Zhao', 100, 1, 'second look: bone fine'),
];

describe('feedback sheet', () => {
  it('sorts text by the locale without regard to case or accents, numbers numerically, ties by seq', () => {
    expect(sortEntries(entries, 'name', 'ascending').map((e) => e.seq)).toEqual([2, 3, 1, 4]);
    expect(sortEntries(entries, 'quality', 'descending').map((e) => e.seq)).toEqual([4, 1, 3, 2]);
    expect(sortEntries(entries, 'quality', 'ascending').map((e) => e.seq)).toEqual([2, 1, 3, 4]);
    expect(sortEntries(entries, 'createdAt', 'descending').map((e) => e.seq)).toEqual([4, 3, 2, 1]);
  });

  it('filters on every word in any text column and on minimum ranks', () => {
    expect(filterEntries(entries, 'BONE').map((e) => e.seq)).toEqual([1, 4]);
    expect(filterEntries(entries, 'zhao second').map((e) => e.seq)).toEqual([4]);
    expect(filterEntries(entries, '', { quality: 70 }).map((e) => e.seq)).toEqual([1, 3, 4]);
    expect(filterEntries(entries, 'bone', { feature: 10 }).map((e) => e.seq)).toEqual([1]);
    expect(filterEntries(entries, 'nothing like this')).toEqual([]);
  });

  it('labels chart points by reviewer in submission order, numbering repeats', () => {
    const series = chartSeries([entries[3]!, entries[0]!, entries[1]!]);
    expect(series).toEqual({ labels: ['Dr Zhao', 'dr adams', 'Dr Zhao (2)'], quality: [70, 9, 100], feature: [20, 95, 1] });
  });
});

describe('the submitting account', () => {
  it('is searched and sorted like the other text columns', () => {
    expect(filterEntries(entries, 'acct-3').map((e) => e.seq)).toEqual([3]);
    expect(sortEntries(entries, 'account', 'descending').map((e) => e.seq)).toEqual([4, 3, 2, 1]);
  });
});

describe('a sheet with many entries', () => {
  const many = Array.from({ length: 250 }, (_, i) => entry(i + 1, `R${i % 7}`, 1 + (i % 100), 100 - (i % 100)));

  it('pages the list, clamping the page asked for', () => {
    expect(pageOf(many, 1, 100)).toMatchObject({ page: 1, pages: 3 });
    expect(pageOf(many, 3, 100).items.map((e) => e.seq)).toEqual(Array.from({ length: 50 }, (_, i) => 201 + i));
    expect(pageOf(many, 9, 100).page).toBe(3);
    expect(pageOf(many, 0, 100).page).toBe(1);
    expect(pageOf([], 1, 100)).toEqual({ items: [], page: 1, pages: 1 });
  });

  it('bins the ranks in tens, every entry counted once', () => {
    const h = rankHistogram(many);
    expect(h.labels[0]).toBe('1–10');
    expect(h.labels[9]).toBe('91–100');
    expect(h.quality.reduce((a, b) => a + b, 0)).toBe(250);
    // Quality runs 1..100, 1..100, 1..50: 30 in each of the first five bins, 20 in the rest.
    expect(h.quality).toEqual([30, 30, 30, 30, 30, 20, 20, 20, 20, 20]);
    expect(h.feature).toEqual([20, 20, 20, 20, 20, 30, 30, 30, 30, 30]);
  });

  it('draws both ranks over time as a moving mean', () => {
    const m = movingMeans([entry(1, 'a', 10, 90), entry(2, 'b', 20, 80), entry(3, 'c', 60, 40)], 2);
    expect(m.quality).toEqual([10, 15, 40]);
    expect(m.feature).toEqual([90, 85, 60]);
    expect(m.labels).toHaveLength(3);
  });
});
