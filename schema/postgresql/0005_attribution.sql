-- PostgreSQL's 0005_attribution.sql (issue 20): schema/0005_attribution.sql in PostgreSQL's types,
-- with the same tables, columns, column order, keys and checks (BIGINT for INTEGER, DOUBLE
-- PRECISION for REAL, an identity column for INTEGER PRIMARY KEY). postgres_schema_test checks that
-- the two stay alike.
--
-- attribution (issue 18): each rally records what played it, the strategy, its parameters and
-- the coach's objectives, since the coach may change them mid-match (set_strategy,
-- set_objectives). Rallies stored before this migration get their match's strategy and params,
-- and NULL objectives (not known).
ALTER TABLE rallies ADD COLUMN strategy TEXT;    -- registry name ("corner")
ALTER TABLE rallies ADD COLUMN params TEXT;      -- the strategy's parameters: a JSON object
ALTER TABLE rallies ADD COLUMN objectives TEXT;  -- the coach's objectives: a JSON array, or NULL

UPDATE rallies
   SET strategy = (SELECT m.strategy FROM matches m WHERE m.id = rallies.match_id),
       params   = (SELECT m.params FROM matches m WHERE m.id = rallies.match_id);

CREATE INDEX rallies_strategy ON rallies (strategy);
