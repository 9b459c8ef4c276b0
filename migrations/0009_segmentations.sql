-- Segmentations: label pages beside a dataset's montage (contracts/segmentation.ts), in R2 under
-- <object_prefix>/labels/<id>/; a dataset gains and loses them after it is stored, and they go with it.
CREATE TABLE segmentations (
  id TEXT PRIMARY KEY CHECK (length(id) = 24),
  dataset_id TEXT NOT NULL REFERENCES datasets (id) ON DELETE CASCADE,
  title TEXT NOT NULL CHECK (length(title) BETWEEN 1 AND 200),
  manifest TEXT NOT NULL CHECK (json_valid(manifest)),
  created_by TEXT REFERENCES users (id) ON DELETE SET NULL,
  created_at INTEGER NOT NULL,
  UNIQUE (dataset_id, title)
);
CREATE INDEX segmentations_by_dataset ON segmentations (dataset_id, created_at);
-- Verdicts on segments (contracts/api/verdicts.ts): one per reviewer and segment, replaced when
-- changed (the audit log keeps each change); they go with their segmentation.
CREATE TABLE segment_verdicts (
  id TEXT PRIMARY KEY,
  dataset_id TEXT NOT NULL REFERENCES datasets (id) ON DELETE CASCADE,
  segmentation_id TEXT NOT NULL REFERENCES segmentations (id) ON DELETE CASCADE,
  segment_value INTEGER NOT NULL,
  user_id TEXT REFERENCES users (id) ON DELETE SET NULL,
  verdict TEXT NOT NULL CHECK (verdict IN ('accept', 'correct', 'reject')),
  comment TEXT NOT NULL DEFAULT '' CHECK (length(comment) <= 2000),
  mark_id TEXT REFERENCES marks (id) ON DELETE SET NULL,
  created_at INTEGER NOT NULL,
  updated_at INTEGER NOT NULL,
  UNIQUE (segmentation_id, segment_value, user_id)
);
CREATE INDEX segment_verdicts_by_dataset ON segment_verdicts (dataset_id, segmentation_id, segment_value);
