-- shakelab: foreign-keys-off
-- Schema version 5: an identification an operator aborts ends 'aborted' (issue 12), as a run
-- does, instead of 'failed'. SQLite cannot alter a CHECK constraint, so the table is rebuilt
-- (https://sqlite.org/lang_altertable.html, "other kinds of table schema changes"): the
-- runner switches foreign keys off around this transaction, so dropping the old table does
-- not cascade into its spectra, and checks every reference before it commits.
CREATE TABLE identifications_v5 (
  id          INTEGER PRIMARY KEY,
  status      TEXT NOT NULL DEFAULT 'queued'
              CHECK (status IN ('queued', 'running', 'completed', 'aborted', 'failed',
                                'interrupted')),
  request     TEXT NOT NULL,
  created_at  TEXT NOT NULL,
  started_at  TEXT,
  finished_at TEXT,
  created_by  TEXT NOT NULL,
  error       TEXT,
  hydraulics  TEXT,
  quality     TEXT,
  table_name  TEXT NOT NULL DEFAULT 'table-1' CHECK (length(table_name) > 0)
);
INSERT INTO identifications_v5 (id, status, request, created_at, started_at, finished_at,
                                created_by, error, hydraulics, quality, table_name)
  SELECT id, status, request, created_at, started_at, finished_at, created_by, error,
         hydraulics, quality, table_name
  FROM identifications;
DROP TABLE identifications;
ALTER TABLE identifications_v5 RENAME TO identifications;
CREATE INDEX identifications_by_status ON identifications (status);
CREATE INDEX identifications_by_table ON identifications (table_name, id);
