-- 0008: each server's own lease (issue 20). Servers may run with different leases (serve
-- --db-lease; the command line's default), so each row says until when its server counts as
-- alive: its heartbeat plus its own lease, renewed with the heartbeat. A sweep marks aborted the
-- running rows of servers whose expires_at has passed (a row without one, from before this
-- migration, by its heartbeat and the sweeper's lease, as before).
ALTER TABLE servers ADD COLUMN expires_at TEXT;  -- ISO 8601 UTC, as the others
