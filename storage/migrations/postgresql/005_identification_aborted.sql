-- Schema version 5: an identification an operator aborts ends 'aborted' (issue 12), as a run
-- does, instead of 'failed'.
ALTER TABLE identifications DROP CONSTRAINT identifications_status_check;
ALTER TABLE identifications ADD CONSTRAINT identifications_status_check
  CHECK (status IN ('queued', 'running', 'completed', 'aborted', 'failed', 'interrupted'));
