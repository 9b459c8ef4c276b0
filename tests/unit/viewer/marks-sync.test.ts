import { describe, expect, it } from 'vitest';
import type { Mark } from '../../../contracts/api/marks';
import { createMarkStore, pushedChange } from '../../../site/src/viewer/marks-sync';

describe('a pushed change of marks', () => {
  it('is applied when the reader has everything before it, ignored when old, and asked for when one is missing', () => {
    expect(pushedChange(10, { after: 10, cursor: 14 })).toBe('apply');
    // The reader is ahead of `after` (it fetched meanwhile) but not of this change: still whole.
    expect(pushedChange(12, { after: 10, cursor: 14 })).toBe('apply');
    expect(pushedChange(14, { after: 10, cursor: 14 })).toBe('stale');
    expect(pushedChange(20, { after: 10, cursor: 14 })).toBe('stale');
    // An event between the reader's cursor and this one never reached it.
    expect(pushedChange(9, { after: 10, cursor: 14 })).toBe('gap');
    expect(pushedChange(0, { after: 0, cursor: 1 })).toBe('apply');
  });
});

describe('a reader’s store of marks', () => {
  const mark = (id: string, createdAt: number) => ({ id, createdAt }) as unknown as Mark;

  it('applies pages of changes, keeps the highest cursor, lists marks in the order they were made, and says when nothing changed', () => {
    const store = createMarkStore();
    expect(store.apply({ marks: [mark('b', 20), mark('a', 10), mark('c', 20)], deleted: [], cursor: 5 })).toBe(true);
    expect(store.sorted().map((m) => m.id)).toEqual(['a', 'b', 'c']);
    expect(store.apply({ marks: [], deleted: ['b'], cursor: 7 })).toBe(true);
    expect(store.sorted().map((m) => m.id)).toEqual(['a', 'c']);
    expect(store.apply({ marks: [], deleted: [], cursor: 3 })).toBe(false);
    expect(store.cursor).toBe(7);
  });
});
