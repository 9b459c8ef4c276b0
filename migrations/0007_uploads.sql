-- Migration 0007: datasets uploaded from the admin page. The admin's browser converts the study and
-- sends each page; an upload holds the manifest (as the Worker checked it) and which of its objects
-- have arrived intact. Its ticket is kept only as a hash. The dataset row is made when every object
-- is verified, so a study never shows in a list half uploaded; an upload left past its expiry is
-- removed with its objects by the hourly housekeeping.
CREATE TABLE uploads (
  id TEXT PRIMARY KEY,
  ticket_hash TEXT NOT NULL,
  created_by TEXT NOT NULL REFERENCES users (id) ON DELETE CASCADE,
  title TEXT NOT NULL CHECK (length(title) BETWEEN 1 AND 200),
  description TEXT NOT NULL DEFAULT '' CHECK (length(description) <= 10000),
  object_prefix TEXT NOT NULL UNIQUE,
  manifest TEXT NOT NULL,
  manifest_hash TEXT NOT NULL,
  dataset_id TEXT,
  created_at INTEGER NOT NULL,
  expires_at INTEGER NOT NULL
);
CREATE INDEX uploads_by_manifest ON uploads (created_by, manifest_hash);
CREATE INDEX uploads_by_expiry ON uploads (expires_at);
CREATE TABLE upload_objects (
  upload_id TEXT NOT NULL REFERENCES uploads (id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  bytes INTEGER NOT NULL,
  sha256 TEXT NOT NULL,
  verified_at INTEGER,
  PRIMARY KEY (upload_id, name)
);
