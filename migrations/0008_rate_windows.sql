-- Fixed-window counters, one row per key: per-user write budgets (marks, feedback) and the tally of
-- denied requests that the audit log reports in aggregate (one row when denials start, one with the
-- count of the rest when the window ends), so looping a forbidden route cannot grow the log.
CREATE TABLE rate_windows (
  key TEXT PRIMARY KEY,
  window_start INTEGER NOT NULL,
  count INTEGER NOT NULL CHECK (count >= 0),
  -- The count of the window that ended when this one began (the denials it did not log one by one).
  carry INTEGER NOT NULL DEFAULT 0 CHECK (carry >= 0)
);
CREATE INDEX rate_windows_start ON rate_windows (window_start);
