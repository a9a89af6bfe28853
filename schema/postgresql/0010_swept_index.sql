-- PostgreSQL's 0010_swept_index.sql (issue 20): schema/0010_swept_index.sql, the same partial
-- indexes. postgres_schema_test checks that both dialects have them.
--
-- 0010: the sweeps' marks indexed (issue 20). A sweep whose COMMIT was lost finds the rows it
-- marked by aborted_by (store_leases.cpp), and a stream part written by a sweeper looks its match
-- up by it (store_events.cpp); nearly every row has NULL there, so the indexes hold only the
-- marked rows. A migration of its own rather than an edit of 0009, which was already committed.
CREATE INDEX matches_by_sweep ON matches (aborted_by) WHERE aborted_by IS NOT NULL;
CREATE INDEX training_sessions_by_sweep ON training_sessions (aborted_by)
  WHERE aborted_by IS NOT NULL;
