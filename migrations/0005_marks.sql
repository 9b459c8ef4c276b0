-- Migration 0005: marks (points, rulers, regions, surface points) in patient space, and each
-- dataset's change log, the cursor that live readers and reconnecting ones catch up from.
CREATE TABLE marks (
  id TEXT PRIMARY KEY,
  dataset_id TEXT NOT NULL REFERENCES datasets (id) ON DELETE CASCADE,
  user_id TEXT REFERENCES users (id) ON DELETE SET NULL,
  kind TEXT NOT NULL CHECK (kind IN ('point', 'surface', 'ruler', 'ellipse', 'polygon')),
  plane TEXT CHECK (plane IS NULL OR plane IN ('axial', 'coronal', 'sagittal')),
  points TEXT NOT NULL CHECK (json_valid(points)),
  label TEXT NOT NULL DEFAULT '' CHECK (length(label) <= 80),
  note TEXT NOT NULL DEFAULT '' CHECK (length(note) <= 2000),
  colour TEXT NOT NULL CHECK (length(colour) = 7),
  view_state TEXT NOT NULL DEFAULT '' CHECK (length(view_state) <= 8000),
  created_at INTEGER NOT NULL,
  updated_at INTEGER NOT NULL
);
CREATE INDEX marks_by_dataset ON marks (dataset_id, created_at);
CREATE INDEX marks_by_author ON marks (dataset_id, user_id);

CREATE TABLE dataset_events (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  dataset_id TEXT NOT NULL REFERENCES datasets (id) ON DELETE CASCADE,
  kind TEXT NOT NULL CHECK (kind IN ('mark.created', 'mark.updated', 'mark.deleted')),
  subject TEXT NOT NULL,
  at INTEGER NOT NULL
);
CREATE INDEX dataset_events_by_dataset ON dataset_events (dataset_id, seq);
