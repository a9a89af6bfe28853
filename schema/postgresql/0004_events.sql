-- PostgreSQL's 0004_events.sql (issue 20): schema/0004_events.sql in PostgreSQL's types, with the
-- same tables, columns, column order, keys and checks (BIGINT for INTEGER, DOUBLE PRECISION for
-- REAL, an identity column for INTEGER PRIMARY KEY). postgres_schema_test checks that the two stay
-- alike.
--
-- 0004: the event stream of every match (issue 18, Replay): exactly the envelopes
-- {"type", "match", "seq", "payload"} its watchers got on /ws, in order. One row per part of
-- the stream: a rally's events (the objectives_changed / strategy_changed announced for it, its
-- rally_started … point), written in the rally's own transaction; the match_started event; a
-- game_over (with the index of the rally that ended the game); the match_over event (with the
-- events of a rally cut short by a stop, if any, in a row of that rally before it). Matches
-- played before this migration have no events.

CREATE TABLE match_events (
  match_id  BIGINT NOT NULL REFERENCES matches (id) ON DELETE CASCADE,
  first_seq BIGINT NOT NULL,              -- the seq of its first envelope
  last_seq  BIGINT NOT NULL,              -- of its last: the envelopes have every seq between
  rally     BIGINT,                       -- the rally's index; NULL: match_started, match_over
  envelopes TEXT    NOT NULL,              -- a JSON array of the envelopes, as sent
  CHECK (last_seq >= first_seq),
  PRIMARY KEY (match_id, first_seq)
);
CREATE INDEX match_events_by_rally ON match_events (match_id, rally, first_seq);
