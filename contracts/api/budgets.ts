const HOUR_MS = 60 * 60 * 1000;

/**
 * Per-user write budgets: how many writes of each kind one account may make in an hour (the
 * Worker answers 429 past them, worker/src/auth/budgets.ts). Far above any reader's pace (a mark
 * every 3 s for an hour; a feedback entry every 12 s; a segment's verdict every 3 s), they bound what a looping client can add to
 * the change log, the audit log and the feedback sheet.
 */
export const WRITE_BUDGETS = {
  marks: { limit: 1200, windowMs: HOUR_MS },
  feedback: { limit: 300, windowMs: HOUR_MS },
  verdicts: { limit: 1200, windowMs: HOUR_MS },
} as const;
