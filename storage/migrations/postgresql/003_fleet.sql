-- Schema version 3 (PostgreSQL dialect): a fleet of shake tables in one archive, compressed
-- signals, retention. Every spec, identification, approval, run and audit entry names the
-- table (server) that made it; records from before the fleet belong to 'table-1'.
ALTER TABLE specs ADD COLUMN table_name TEXT NOT NULL DEFAULT 'table-1'
  CHECK (length(table_name) > 0);
ALTER TABLE identifications ADD COLUMN table_name TEXT NOT NULL DEFAULT 'table-1'
  CHECK (length(table_name) > 0);
ALTER TABLE identification_approvals ADD COLUMN table_name TEXT NOT NULL DEFAULT 'table-1'
  CHECK (length(table_name) > 0);
ALTER TABLE runs ADD COLUMN table_name TEXT NOT NULL DEFAULT 'table-1'
  CHECK (length(table_name) > 0);
ALTER TABLE audit_log ADD COLUMN table_name TEXT NOT NULL DEFAULT 'table-1';

-- Each table has its own approved identification (its own hydraulics).
DROP INDEX identification_approvals_one_current;
CREATE UNIQUE INDEX identification_approvals_one_current_per_table
  ON identification_approvals (table_name) WHERE superseded_at IS NULL;

-- Listings are per table, newest first.
CREATE INDEX specs_by_table ON specs (table_name, id);
CREATE INDEX identifications_by_table ON identifications (table_name, id);
CREATE INDEX runs_by_table ON runs (table_name, id);

-- Signals: how the samples are encoded (storage/signal_codec.hpp) and the bytes stored.
-- Rows written before version 3 are raw little-endian float64.
ALTER TABLE run_signals ADD COLUMN codec TEXT NOT NULL DEFAULT 'f64le';
ALTER TABLE run_signals ADD COLUMN stored_bytes BIGINT NOT NULL DEFAULT 0;
UPDATE run_signals SET stored_bytes = octet_length(data);

-- Retention: a run whose signals were deleted keeps its row and metrics.
ALTER TABLE runs ADD COLUMN signals_deleted_at TEXT;
