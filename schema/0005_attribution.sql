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
