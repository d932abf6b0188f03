-- ShakeLab archive, schema version 1: the lab record.
-- Documents (spec bodies, requests, metrics, parameters) are JSON text owned by the server;
-- the archive stores them opaquely. Times are RFC 3339 UTC text. Numeric arrays are BLOBs of
-- little-endian IEEE-754 float64 (complex: interleaved re, im).

CREATE TABLE specs (
  id              INTEGER PRIMARY KEY,
  name            TEXT NOT NULL,
  created_at      TEXT NOT NULL,
  created_by      TEXT NOT NULL,
  reference_kind  TEXT NOT NULL,
  controller_kind TEXT NOT NULL,
  document        TEXT NOT NULL,
  summary         TEXT NOT NULL DEFAULT '{}'
);

CREATE TABLE identifications (
  id          INTEGER PRIMARY KEY,
  status      TEXT NOT NULL DEFAULT 'queued'
              CHECK (status IN ('queued', 'running', 'completed', 'failed', 'interrupted')),
  request     TEXT NOT NULL,
  created_at  TEXT NOT NULL,
  started_at  TEXT,
  finished_at TEXT,
  created_by  TEXT NOT NULL,
  error       TEXT,
  hydraulics  TEXT,
  quality     TEXT
);

-- One row per named spectrum (freq_hz, af, frf, if, coherence, voltage_frf, ...).
CREATE TABLE identification_spectra (
  identification_id INTEGER NOT NULL REFERENCES identifications (id) ON DELETE CASCADE,
  name              TEXT NOT NULL CHECK (length(name) > 0),
  kind              TEXT NOT NULL CHECK (kind IN ('real', 'complex')),
  data              BLOB NOT NULL,
  PRIMARY KEY (identification_id, name)
);

-- Approval history: the current approval is the one row with superseded_at NULL.
CREATE TABLE identification_approvals (
  id                INTEGER PRIMARY KEY,
  identification_id INTEGER NOT NULL REFERENCES identifications (id) ON DELETE RESTRICT,
  approved_by       TEXT NOT NULL,
  approved_at       TEXT NOT NULL,
  superseded_at     TEXT
);
-- At most one current approval in the whole archive.
CREATE UNIQUE INDEX identification_approvals_one_current
  ON identification_approvals (superseded_at IS NULL) WHERE superseded_at IS NULL;

CREATE TABLE runs (
  id                INTEGER PRIMARY KEY,
  spec_id           INTEGER NOT NULL REFERENCES specs (id) ON DELETE RESTRICT,
  identification_id INTEGER REFERENCES identifications (id) ON DELETE RESTRICT,
  status            TEXT NOT NULL DEFAULT 'queued'
                    CHECK (status IN ('queued', 'running', 'completed', 'aborted', 'failed',
                                      'interrupted')),
  level_db          REAL NOT NULL,
  request           TEXT NOT NULL,
  created_at        TEXT NOT NULL,
  started_at        TEXT,
  finished_at       TEXT,
  created_by        TEXT NOT NULL,
  metrics           TEXT,
  abort_reason      TEXT,
  abort_detail      TEXT,
  abort_time_s      REAL,
  error             TEXT
);

-- Archived time histories: float64 samples at a constant step dt_s.
CREATE TABLE run_signals (
  run_id  INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  name    TEXT NOT NULL CHECK (length(name) > 0),
  dt_s    REAL NOT NULL CHECK (dt_s > 0),
  samples INTEGER NOT NULL CHECK (samples >= 0),
  data    BLOB NOT NULL,
  PRIMARY KEY (run_id, name)
);

CREATE TABLE audit_log (
  id      INTEGER PRIMARY KEY,
  at      TEXT NOT NULL,
  actor   TEXT NOT NULL,
  role    TEXT NOT NULL,
  action  TEXT NOT NULL,
  target  TEXT NOT NULL,
  outcome INTEGER NOT NULL,
  detail  TEXT NOT NULL DEFAULT ''
);

-- Only the SHA-256 of a token is stored; the token itself is shown once at creation.
CREATE TABLE api_tokens (
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL,
  role       TEXT NOT NULL CHECK (role IN ('viewer', 'operator', 'engineer')),
  hash       TEXT NOT NULL UNIQUE CHECK (length(hash) = 64 AND hash NOT GLOB '*[^0-9a-f]*'),
  created_at TEXT NOT NULL,
  revoked_at TEXT
);
