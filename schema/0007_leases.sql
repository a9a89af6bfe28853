-- 0007: who runs what (issue 20). Several servers may share one PostgreSQL database; each
-- running server has a row here, its heartbeat renewed while it lives (every third of the lease),
-- and each match and training session names the server that runs it. A running row whose
-- server's heartbeat is older than the lease (or whose server is gone, or which names none: rows
-- from before this migration) is marked aborted by any server that sees it. A SQLite file has one
-- writing process (its lock), which marks every running row aborted when it opens, as before.
CREATE TABLE servers (
  id         TEXT PRIMARY KEY,  -- random, per process
  started_at TEXT NOT NULL,
  heartbeat  TEXT NOT NULL      -- the time of its last renewal (ISO 8601 UTC, as the others)
);

ALTER TABLE matches ADD COLUMN server_id TEXT;            -- the server that runs it, or NULL
ALTER TABLE training_sessions ADD COLUMN server_id TEXT;
