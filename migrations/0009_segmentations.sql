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
