-- Tessera: the canonical database schema (D1 / SQLite).
-- migrations/ reproduce exactly this; tests/worker/schema.test.ts checks it.
-- Times are integer milliseconds since the Unix epoch (UTC). Ids are opaque random strings.

CREATE TABLE users (
  id TEXT PRIMARY KEY,
  username TEXT NOT NULL UNIQUE COLLATE NOCASE CHECK (length(username) BETWEEN 1 AND 64),
  display_name TEXT NOT NULL DEFAULT '' CHECK (length(display_name) <= 200),
  email TEXT NOT NULL DEFAULT '' CHECK (length(email) <= 254),
  phone TEXT NOT NULL DEFAULT '' CHECK (length(phone) <= 40),
  role TEXT NOT NULL CHECK (role IN ('admin', 'clinician', 'viewer')),
  password_hash TEXT NOT NULL,
  must_change_password INTEGER NOT NULL DEFAULT 1 CHECK (must_change_password IN (0, 1)),
  disabled INTEGER NOT NULL DEFAULT 0 CHECK (disabled IN (0, 1)),
  totp_secret TEXT,
  totp_enabled INTEGER NOT NULL DEFAULT 0 CHECK (totp_enabled IN (0, 1)),
  totp_last_step INTEGER NOT NULL DEFAULT 0,
  created_at INTEGER NOT NULL,
  updated_at INTEGER NOT NULL
);

-- One-time recovery codes for the second factor; only their hashes are kept.
CREATE TABLE recovery_codes (
  user_id TEXT NOT NULL REFERENCES users (id) ON DELETE CASCADE,
  code_hash TEXT NOT NULL,
  used_at INTEGER,
  PRIMARY KEY (user_id, code_hash)
);

-- One-time invitations, only their hashes kept: 'password' (an invitation link that sets the
-- account's password) or 'totp' (lets the account enrol its second factor). Short-lived, used once.
CREATE TABLE invites (
  code_hash TEXT PRIMARY KEY,
  user_id TEXT NOT NULL REFERENCES users (id) ON DELETE CASCADE,
  purpose TEXT NOT NULL CHECK (purpose IN ('password', 'totp')),
  created_by TEXT,
  created_at INTEGER NOT NULL,
  expires_at INTEGER NOT NULL
);
CREATE INDEX invites_by_user ON invites (user_id, purpose);

-- Sessions: only the SHA-256 of the 256-bit token is stored.
CREATE TABLE sessions (
  token_hash TEXT PRIMARY KEY,
  user_id TEXT NOT NULL REFERENCES users (id) ON DELETE CASCADE,
  created_at INTEGER NOT NULL,
  last_seen_at INTEGER NOT NULL,
  expires_at INTEGER NOT NULL,
  user_agent TEXT NOT NULL DEFAULT '',
  mfa INTEGER NOT NULL DEFAULT 0 CHECK (mfa IN (0, 1))
);
CREATE INDEX sessions_by_user ON sessions (user_id);
CREATE INDEX sessions_by_expiry ON sessions (expires_at);

-- Per-account sign-in failure counter (throttling). Keyed by the normalised username,
-- whether or not such a user exists, so unknown and known names behave the same.
-- One row per throttle key: 'acct:<name>|<address>', 'addr:<address>' or 'pw:<user id>'
-- (the column keeps its first name). failures counts claimed attempts since the last success,
-- denied the refused ones since the last allowed attempt (reported in one audit row).
CREATE TABLE login_throttle (
  username_key TEXT PRIMARY KEY,
  failures INTEGER NOT NULL DEFAULT 0 CHECK (failures >= 0),
  window_start INTEGER NOT NULL,
  hour_failures INTEGER NOT NULL DEFAULT 0 CHECK (hour_failures >= 0),
  last_failure_at INTEGER NOT NULL,
  locked_until INTEGER NOT NULL DEFAULT 0,
  denied INTEGER NOT NULL DEFAULT 0 CHECK (denied >= 0)
);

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

-- A dataset is a converted study: its montage pages and manifest live in R2 under object_prefix.
CREATE TABLE datasets (
  id TEXT PRIMARY KEY,
  title TEXT NOT NULL CHECK (length(title) BETWEEN 1 AND 200),
  description TEXT NOT NULL DEFAULT '' CHECK (length(description) <= 10000),
  modality TEXT NOT NULL DEFAULT 'OT' CHECK (length(modality) BETWEEN 1 AND 16),
  object_prefix TEXT NOT NULL UNIQUE,
  manifest TEXT NOT NULL CHECK (json_valid(manifest)),
  created_by TEXT REFERENCES users (id) ON DELETE SET NULL,
  created_at INTEGER NOT NULL,
  updated_at INTEGER NOT NULL
);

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

CREATE TABLE dataset_grants (
  dataset_id TEXT NOT NULL REFERENCES datasets (id) ON DELETE CASCADE,
  user_id TEXT NOT NULL REFERENCES users (id) ON DELETE CASCADE,
  granted_by TEXT REFERENCES users (id) ON DELETE SET NULL,
  granted_at INTEGER NOT NULL,
  PRIMARY KEY (dataset_id, user_id)
);
CREATE INDEX dataset_grants_by_user ON dataset_grants (user_id);

-- Feedback: the paper's table-per-dataset, normalised. seq is the cursor for live updates.
CREATE TABLE feedback (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  dataset_id TEXT NOT NULL REFERENCES datasets (id) ON DELETE CASCADE,
  user_id TEXT REFERENCES users (id) ON DELETE SET NULL,
  idempotency_key TEXT NOT NULL CHECK (length(idempotency_key) BETWEEN 8 AND 128),
  name TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 200),
  email TEXT NOT NULL CHECK (length(email) <= 254),
  phone TEXT NOT NULL CHECK (length(phone) <= 40),
  quality INTEGER NOT NULL CHECK (quality BETWEEN 1 AND 100),
  feature INTEGER NOT NULL CHECK (feature BETWEEN 1 AND 100),
  comments TEXT NOT NULL DEFAULT '' CHECK (length(comments) <= 5000),
  view_state TEXT NOT NULL DEFAULT '' CHECK (length(view_state) <= 8000),
  created_at INTEGER NOT NULL,
  UNIQUE (dataset_id, idempotency_key)
);
CREATE INDEX feedback_by_dataset ON feedback (dataset_id, seq);

-- Marks: what a reader points at, in patient space (RAS mm, as JSON [[x, y, z], ...]).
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

-- Each dataset's change log, in order: the cursor live readers (and reconnecting ones) catch up from.
CREATE TABLE dataset_events (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  dataset_id TEXT NOT NULL REFERENCES datasets (id) ON DELETE CASCADE,
  kind TEXT NOT NULL CHECK (kind IN ('mark.created', 'mark.updated', 'mark.deleted')),
  subject TEXT NOT NULL,
  at INTEGER NOT NULL
);
CREATE INDEX dataset_events_by_dataset ON dataset_events (dataset_id, seq);

-- The marks a feedback entry cites (of its own dataset); a citation goes with the entry or the mark.
CREATE TABLE feedback_marks (
  feedback_id TEXT NOT NULL REFERENCES feedback (id) ON DELETE CASCADE,
  mark_id TEXT NOT NULL REFERENCES marks (id) ON DELETE CASCADE,
  PRIMARY KEY (feedback_id, mark_id)
);
CREATE INDEX feedback_marks_by_mark ON feedback_marks (mark_id);

-- Datasets uploaded from the admin page, until every object is verified (the ticket kept as a hash).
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
  expires_at INTEGER NOT NULL,
  segmentations TEXT NOT NULL DEFAULT '[]' CHECK (json_valid(segmentations))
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

-- Append-only record of every security event. No foreign keys: history outlives its subjects.
CREATE TABLE audit_log (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  at INTEGER NOT NULL,
  actor_id TEXT,
  action TEXT NOT NULL CHECK (length(action) BETWEEN 1 AND 64),
  target TEXT NOT NULL DEFAULT '',
  outcome TEXT NOT NULL CHECK (outcome IN ('ok', 'denied', 'failed')),
  detail TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(detail))
);
CREATE INDEX audit_log_by_time ON audit_log (at);
CREATE INDEX audit_log_by_actor ON audit_log (actor_id, seq);
CREATE INDEX audit_log_by_action ON audit_log (action, seq);

CREATE TRIGGER audit_log_no_update BEFORE UPDATE ON audit_log
BEGIN
  SELECT RAISE(ABORT, 'audit_log is append-only');
END;

CREATE TRIGGER audit_log_no_delete BEFORE DELETE ON audit_log
BEGIN
  SELECT RAISE(ABORT, 'audit_log is append-only');
END;

-- Patient groups (contracts/api/groups.ts): datasets an admin states are of one patient, so a study
-- can be read beside its prior. The converter keeps nothing identifying, so the link is the admin's
-- statement, and so is the order: each member carries the admin's label and study date ("CT
-- 2025-03"), not its upload time. A group has no name of its own (a name could identify the
-- patient); a dataset is in one group at most, and leaves it when deleted.
CREATE TABLE patient_groups (
  id TEXT PRIMARY KEY,
  created_by TEXT REFERENCES users (id) ON DELETE SET NULL,
  created_at INTEGER NOT NULL,
  updated_at INTEGER NOT NULL
);
CREATE TABLE patient_group_members (
  dataset_id TEXT PRIMARY KEY REFERENCES datasets (id) ON DELETE CASCADE,
  group_id TEXT NOT NULL REFERENCES patient_groups (id) ON DELETE CASCADE,
  label TEXT NOT NULL CHECK (length(label) BETWEEN 1 AND 80),
  study_date TEXT NOT NULL CHECK (study_date GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]'),
  UNIQUE (group_id, label)
);
CREATE INDEX patient_group_members_by_group ON patient_group_members (group_id, study_date, label);
