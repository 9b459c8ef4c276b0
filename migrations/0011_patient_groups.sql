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
