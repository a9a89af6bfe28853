-- PostgreSQL's 0009_swept.sql (issue 20): schema/0009_swept.sql in PostgreSQL's types, the same
-- columns. postgres_schema_test checks that the two stay alike.
--
-- 0009: which sweep aborted a row (issue 20). A server that sweeps the running rows of servers
-- whose lease expired (store_leases.cpp) marks each one aborted with its own id and the number
-- of that sweep ("<server id>/<n>"), NULL for every other row. So a stream part is written only
-- into a match no sweep ended (the server's own end included), and a sweep whose COMMIT was lost
-- finds the rows it did mark.
ALTER TABLE matches ADD COLUMN aborted_by TEXT;
ALTER TABLE training_sessions ADD COLUMN aborted_by TEXT;
