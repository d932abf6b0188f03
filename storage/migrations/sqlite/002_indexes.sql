-- Schema version 2: indexes for the list and recovery queries of the API.
CREATE INDEX runs_by_spec ON runs (spec_id, id);
CREATE INDEX runs_by_identification ON runs (identification_id);
CREATE INDEX runs_by_status ON runs (status);
CREATE INDEX identifications_by_status ON identifications (status);
CREATE INDEX identification_approvals_by_identification
  ON identification_approvals (identification_id, id);
CREATE INDEX audit_log_by_actor ON audit_log (actor, id);
