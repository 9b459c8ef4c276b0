-- Migration 0006: a feedback entry may cite marks of its dataset; the citation goes with either.
CREATE TABLE feedback_marks (
  feedback_id TEXT NOT NULL REFERENCES feedback (id) ON DELETE CASCADE,
  mark_id TEXT NOT NULL REFERENCES marks (id) ON DELETE CASCADE,
  PRIMARY KEY (feedback_id, mark_id)
);
CREATE INDEX feedback_marks_by_mark ON feedback_marks (mark_id);
