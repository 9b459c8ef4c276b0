-- Migration 0004: one-time invitations, kept only as hashes. 'password' is an invitation link that
-- lets a new (or reset) account choose its password; 'totp' lets an account enrol its second factor,
-- so a stolen password alone cannot take an account whose second factor was never set or was reset.
CREATE TABLE invites (
  code_hash TEXT PRIMARY KEY,
  user_id TEXT NOT NULL REFERENCES users (id) ON DELETE CASCADE,
  purpose TEXT NOT NULL CHECK (purpose IN ('password', 'totp')),
  created_by TEXT,
  created_at INTEGER NOT NULL,
  expires_at INTEGER NOT NULL
);
CREATE INDEX invites_by_user ON invites (user_id, purpose);
