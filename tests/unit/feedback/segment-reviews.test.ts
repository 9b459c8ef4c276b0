import { describe, expect, it } from 'vitest';
import type { VerdictEntry } from '../../../contracts/api/verdicts';
import { reviewRows, segmentViewUrl } from '../../../site/src/feedback/segment-reviews';
import { summarise, summaryText, verdictLine } from '../../../site/src/viewer/verdict-summary';

const verdict = (segmentation: string, segment: number, v: VerdictEntry['verdict'], author: string | null, comment = ''): VerdictEntry => ({
  segmentation,
  segment,
  verdict: v,
  comment,
  mark: null,
  author,
  mine: false,
  updatedAt: 0,
});
const seg = (value: number, name: string) => ({ value, name });

describe('segment reviews', () => {
  const verdicts = [
    verdict('s1', 2, 'accept', 'ann'),
    verdict('s1', 2, 'correct', 'bob', 'leaks'),
    verdict('s1', 5, 'reject', null),
    verdict('s2', 2, 'accept', 'ann'),
  ];

  it('sums the verdicts on one segment of one segmentation, each reviewer under their verdict', () => {
    expect(summarise(verdicts, 's1', 2)).toEqual({ accept: ['ann'], correct: ['bob'], reject: [] });
    expect(summarise(verdicts, 's1', 5)).toEqual({ accept: [], correct: [], reject: ['a deleted account'] });
    expect(summaryText(summarise(verdicts, 's1', 2))).toBe('1 accepted, 1 needs correction');
    expect(summaryText(summarise(verdicts, 's1', 9))).toBe('No verdict yet');
    expect(verdictLine(verdicts[1]!)).toBe('bob: Needs correction: leaks');
  });

  it('gives the sheet one row per segment of each segmentation, in order, with a link to the viewer on it', () => {
    const rows = reviewRows(
      [
        { id: 's1', title: 'AI v1', segments: [seg(2, 'Liver'), seg(5, 'Spleen')] },
        { id: 's2', title: 'manual', segments: [seg(2, 'Liver')] },
      ],
      verdicts,
    );
    expect(rows.map((r) => [r.title, r.name, r.summary.accept.length, r.summary.correct.length, r.summary.reject.length])).toEqual([
      ['AI v1', 'Liver', 1, 1, 0],
      ['AI v1', 'Spleen', 0, 0, 1],
      ['manual', 'Liver', 1, 0, 0],
    ]);
    expect(segmentViewUrl('d 1', rows[1]!)).toBe('/viewer/?id=d+1&segmentation=s1&segment=5');
  });
});
