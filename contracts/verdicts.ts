/**
 * The verdicts a reviewer gives a segment, and their names where people read them: shared by the
 * API's schemas (contracts/api/verdicts.ts) and the pages (without the schema library).
 */
export const VERDICTS = ['accept', 'correct', 'reject'] as const;
export type Verdict = (typeof VERDICTS)[number];

/** What each verdict is called on a sheet or a legend. */
export const VERDICT_NAMES: Record<Verdict, string> = { accept: 'Accepted', correct: 'Needs correction', reject: 'Rejected' };
