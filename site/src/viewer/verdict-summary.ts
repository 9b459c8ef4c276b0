/**
 * Verdicts on one segment, summarised for a legend and the sheet: who accepted it, who flagged it
 * as needing correction, who rejected it. Pure.
 */
import type { VerdictEntry } from '../../../contracts/api/verdicts';
import { VERDICT_NAMES, VERDICTS, type Verdict } from '../../../contracts/verdicts';

export type VerdictSummary = Record<Verdict, string[]>;

/** The verdicts on segment `value` of a segmentation, the reviewers' names under each. */
export function summarise(verdicts: readonly VerdictEntry[], segmentation: string, value: number): VerdictSummary {
  const out: VerdictSummary = { accept: [], correct: [], reject: [] };
  for (const v of verdicts)
    if (v.segmentation === segmentation && v.segment === value) out[v.verdict].push(v.author ?? 'a deleted account');
  return out;
}

/** "2 accepted, 1 needs correction" (only the verdicts given), or "No verdict yet". */
export function summaryText(s: VerdictSummary): string {
  const parts = VERDICTS.filter((v) => s[v].length > 0).map((v) => `${s[v].length} ${VERDICT_NAMES[v].toLowerCase()}`);
  return parts.length ? parts.join(', ') : 'No verdict yet';
}

/** One verdict as a line: "ann: Needs correction: the lower edge leaks". */
export function verdictLine(v: VerdictEntry): string {
  return `${v.author ?? 'a deleted account'}: ${VERDICT_NAMES[v.verdict]}${v.comment ? `: ${v.comment}` : ''}`;
}
