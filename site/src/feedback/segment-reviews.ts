/**
 * The sheet's "Segment reviews": per segment of each segmentation, how many reviewers accepted it,
 * flagged it as needing correction or rejected it, who, and a link that opens the viewer on that
 * segment; its CSV; kept fresh as verdicts change. The rows are pure (reviewRows); the rest draws.
 */
import type { SegmentationNames, VerdictEntry } from '../../../contracts/api/verdicts';
import { VERDICT_NAMES, VERDICTS, type Verdict } from '../../../contracts/verdicts';
import { cell, el } from '../ui/dom';
import { summarise, type VerdictSummary } from '../viewer/verdict-summary';

export interface ReviewRow {
  segmentation: string;
  title: string;
  value: number;
  name: string;
  summary: VerdictSummary;
}

/** One row per segment, in the segmentations' order and each one's segment order. */
export function reviewRows(segmentations: SegmentationNames['segmentations'], verdicts: readonly VerdictEntry[]): ReviewRow[] {
  return segmentations.flatMap((s) =>
    s.segments.map((segment) => ({
      segmentation: s.id,
      title: s.title,
      value: segment.value,
      name: segment.name,
      summary: summarise(verdicts, s.id, segment.value),
    })),
  );
}

/** The viewer opened on one segment of one segmentation (viewer.ts reads the parameters). */
export function segmentViewUrl(datasetId: string, row: Pick<ReviewRow, 'segmentation' | 'value'>): string {
  const query = new URLSearchParams({ id: datasetId, segmentation: row.segmentation, segment: String(row.value) });
  return `/viewer/?${query}`;
}

/** "Ann, Bob (Needs correction)" style: each reviewer with their verdict. */
function who(summary: VerdictSummary): string {
  return VERDICTS.flatMap((v: Verdict) => summary[v].map((name) => `${name} (${VERDICT_NAMES[v]})`)).join(', ');
}

/** Draws the rows into the table's body. */
export function renderReviews(body: HTMLTableSectionElement, datasetId: string, rows: readonly ReviewRow[]): void {
  body.replaceChildren(
    ...rows.map((r) =>
      el(
        'tr',
        {},
        { 'data-segment': `${r.segmentation}:${r.value}` },
        cell(r.title),
        cell(r.name),
        ...VERDICTS.map((v) => cell(String(r.summary[v].length))),
        cell(who(r.summary)),
        cell(
          el(
            'a',
            { href: segmentViewUrl(datasetId, r), textContent: 'Open this view' },
            { 'aria-label': `Open this view on ${r.name} (${r.title})` },
          ),
        ),
      ),
    ),
  );
}
