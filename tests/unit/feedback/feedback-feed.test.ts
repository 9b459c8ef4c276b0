import { describe, expect, it } from 'vitest';
import { mergeFeedback, type FeedbackEntry } from '../../../site/src/feedback/feedback-feed';

const e = (seq: number): FeedbackEntry => ({
  id: `id-${seq}`,
  seq,
  name: `R${seq}`,
  account: `user-${seq}`,
  quality: seq,
  feature: seq,
  comments: '',
  view: '',
  marks: [],
  createdAt: seq,
  mine: false,
});

describe('merging live feedback', () => {
  it('appends new entries in seq order and keeps each once', () => {
    const known = [e(1), e(2)];
    const merged = mergeFeedback(known, { entries: [e(4), e(2), e(3)], cursor: 4, total: 4, more: false });
    expect(merged.entries.map((x) => x.seq)).toEqual([1, 2, 3, 4]);
    expect(merged.reload).toBe(false);
  });

  it('asks for a reload when the server has fewer (a deletion) or more (a gap) than known', () => {
    expect(mergeFeedback([e(1), e(2), e(3)], { entries: [], cursor: 3, total: 2, more: false }).reload).toBe(true);
    expect(mergeFeedback([e(1)], { entries: [e(3)], cursor: 3, total: 3, more: false }).reload).toBe(true);
  });

  it('waits for the last page before judging the total', () => {
    expect(mergeFeedback([], { entries: [e(1), e(2)], cursor: 2, total: 5, more: true }).reload).toBe(false);
  });
});
