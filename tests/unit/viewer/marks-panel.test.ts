import { describe, expect, it } from 'vitest';
import { pushedChange } from '../../../site/src/viewer/marks-panel';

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
