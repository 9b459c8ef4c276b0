-- Migration 0003: throttling is keyed on the account at the client's address and on the address
-- alone ('acct:<name>|<address>', 'addr:<address>', 'pw:<user id>'), claimed atomically, with the
-- refused attempts counted for one aggregated audit row. Old rows, keyed by name alone, go.
DELETE FROM login_throttle;
ALTER TABLE login_throttle ADD COLUMN denied INTEGER NOT NULL DEFAULT 0 CHECK (denied >= 0);
