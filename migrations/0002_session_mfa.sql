-- Migration 0002: sessions remember whether the second factor was checked at sign-in.
ALTER TABLE sessions ADD COLUMN mfa INTEGER NOT NULL DEFAULT 0 CHECK (mfa IN (0, 1));
