import { describe, expect, it } from 'vitest';
import type { FeedbackEntry } from '../../../site/src/viewer/feedback-feed';
import { chartSeries, filterEntries, sortEntries } from '../../../site/src/viewer/feedback-sheet-model';

const entry = (seq: number, name: string, quality: number, feature: number, comments = ''): FeedbackEntry => ({ id: `e${seq}`, seq, name, account: `acct-${seq}`, quality, feature, comments, view: '', marks: [], createdAt: 1000 + seq, mine: false });
const entries = [entry(1, 'Dr Zhao', 70, 20, 'Sharp bone edges'), entry(2, 'dr adams', 9, 95, 'Noisy soft tissue'), entry(3, 'Dr Émile', 70, 50), entry(4, 'Dr Zhao', 100, 1, 'second look: bone fine')];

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
