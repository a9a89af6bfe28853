-- 0001: matches, their games, rallies and the robot's strikes; strategy configurations; the
-- coach's objectives; training sessions and their balls. Times are ISO 8601 UTC text
-- ("2026-12-13T05:44:53.123Z"), which sorts as it reads. Applied in one transaction by
-- server/store (the version lives in PRAGMA user_version, not in a table).

CREATE TABLE matches (
  id                     INTEGER PRIMARY KEY,
  status                 TEXT    NOT NULL DEFAULT 'running'
                         CHECK (status IN ('running', 'finished', 'stopped', 'aborted')),
  strategy               TEXT    NOT NULL,
  params                 TEXT    NOT NULL DEFAULT '{}',   -- JSON object
  opponent               TEXT    NOT NULL,
  opponent_profile       TEXT,                            -- JSON object, or NULL
  best_of                INTEGER NOT NULL CHECK (best_of IN (1, 3, 5, 7)),
  seed                   INTEGER NOT NULL,                -- the uint64 seed's bits
  pace                   TEXT    NOT NULL DEFAULT 'fast' CHECK (pace IN ('fast', 'realtime')),
  preset                 TEXT    NOT NULL DEFAULT 'default',
  started_at             TEXT    NOT NULL,
  finished_at            TEXT,
  winner                 TEXT    CHECK (winner IN ('robot', 'opponent')),
  -- running totals, updated with every rally (the summary's at the end)
  rallies                INTEGER NOT NULL DEFAULT 0,
  robot_strikes          INTEGER NOT NULL DEFAULT 0,
  robot_returns_on_table INTEGER NOT NULL DEFAULT 0,
  landed                 INTEGER NOT NULL DEFAULT 0,      -- executed returns that landed
  landing_error_sum      REAL    NOT NULL DEFAULT 0,      -- over them [m]
  mean_landing_error     REAL,                            -- the summary's, when over
  score_robot            INTEGER NOT NULL DEFAULT 0,      -- the game in play
  score_opponent         INTEGER NOT NULL DEFAULT 0,
  robot_points           INTEGER NOT NULL DEFAULT 0,
  opponent_points        INTEGER NOT NULL DEFAULT 0,
  event_hash             TEXT                             -- 16 hex digits, when over
);
CREATE INDEX matches_by_time     ON matches (started_at DESC, id DESC);
CREATE INDEX matches_by_strategy ON matches (strategy, started_at DESC, id DESC);
CREATE INDEX matches_by_opponent ON matches (opponent, started_at DESC, id DESC);
CREATE INDEX matches_by_status   ON matches (status);

CREATE TABLE games (
  match_id       INTEGER NOT NULL REFERENCES matches (id) ON DELETE CASCADE,
  idx            INTEGER NOT NULL,
  score_robot    INTEGER NOT NULL,
  score_opponent INTEGER NOT NULL,
  PRIMARY KEY (match_id, idx)
) WITHOUT ROWID;

CREATE TABLE rallies (
  id             INTEGER PRIMARY KEY,
  match_id       INTEGER NOT NULL REFERENCES matches (id) ON DELETE CASCADE,
  idx            INTEGER NOT NULL,                        -- over the match, from 0
  game           INTEGER NOT NULL,                        -- the game it was played in, from 0
  server         TEXT    NOT NULL CHECK (server IN ('robot', 'opponent')),
  winner         TEXT    NOT NULL CHECK (winner IN ('robot', 'opponent')),
  reason         TEXT    NOT NULL,
  detail         TEXT    NOT NULL DEFAULT '',
  score_robot    INTEGER NOT NULL,                        -- the game's score after it
  score_opponent INTEGER NOT NULL,
  UNIQUE (match_id, idx)
);

CREATE TABLE strikes (
  id               INTEGER PRIMARY KEY,
  rally_id         INTEGER NOT NULL REFERENCES rallies (id) ON DELETE CASCADE,
  idx              INTEGER NOT NULL,                      -- the robot's strikes in the rally
  serve            INTEGER NOT NULL,
  observed         TEXT    NOT NULL,                      -- BallState JSON: what it planned from
  truth            TEXT    NOT NULL,                      -- BallState JSON
  lead_time        REAL    NOT NULL,
  target_x         REAL    NOT NULL,
  target_y         REAL    NOT NULL,
  objectives       TEXT    NOT NULL,                      -- [Objective] JSON
  feasible         INTEGER NOT NULL,
  reason           TEXT,                                  -- why not feasible
  t                REAL    NOT NULL,                      -- T after the bounce [s]
  vx               REAL    NOT NULL,
  vy               REAL    NOT NULL,
  vz               REAL    NOT NULL,
  predicted_x      REAL,                                  -- the planner's landing
  predicted_y      REAL,
  predicted_error  REAL,
  world_x          REAL,                                  -- where it landed in the world
  world_y          REAL,
  error            REAL,                                  -- |world landing − target| [m]
  cost             REAL,
  evaluations      INTEGER NOT NULL,
  plan_time        REAL    NOT NULL,                      -- [s]
  replanned        INTEGER NOT NULL,
  executed         INTEGER NOT NULL,                      -- a strike_executed event came
  hit              INTEGER,
  miss             TEXT,
  on_opponent_half INTEGER,
  UNIQUE (rally_id, idx)
);

CREATE TABLE strategy_configs (
  id         INTEGER PRIMARY KEY,
  strategy   TEXT NOT NULL,
  params     TEXT NOT NULL,                               -- JSON object
  created_at TEXT NOT NULL
);
CREATE INDEX strategy_configs_latest ON strategy_configs (strategy, id DESC);

CREATE TABLE objectives (
  id         INTEGER PRIMARY KEY,
  objectives TEXT NOT NULL,                               -- [Objective] JSON
  updated_at TEXT NOT NULL
);

CREATE TABLE training_sessions (
  id           INTEGER PRIMARY KEY,
  status       TEXT NOT NULL DEFAULT 'running'
               CHECK (status IN ('running', 'finished', 'aborted')),
  drill        TEXT NOT NULL,                             -- Drill JSON
  drill_name   TEXT NOT NULL,
  strategy     TEXT NOT NULL,
  params       TEXT NOT NULL DEFAULT '{}',
  seed         INTEGER NOT NULL,
  preset       TEXT NOT NULL DEFAULT 'default',
  started_at   TEXT NOT NULL,
  finished_at  TEXT,
  fed          INTEGER,
  returned     INTEGER,
  return_rate  REAL,
  mean_error   REAL,
  median_error REAL,
  p90_error    REAL,
  landing_map  TEXT                                       -- [[count] × rows] JSON
);
CREATE INDEX training_sessions_by_time ON training_sessions (started_at DESC, id DESC);
CREATE INDEX training_sessions_by_status ON training_sessions (status);

CREATE TABLE training_balls (
  session_id  INTEGER NOT NULL REFERENCES training_sessions (id) ON DELETE CASCADE,
  idx         INTEGER NOT NULL,
  ball        INTEGER NOT NULL,
  repetition  INTEGER NOT NULL,
  time        REAL    NOT NULL,
  fed         INTEGER NOT NULL,
  aim_x       REAL    NOT NULL,
  aim_y       REAL    NOT NULL,
  aim_speed   REAL    NOT NULL,
  aim_spin    TEXT    NOT NULL,                           -- [x, y, z] JSON
  feasible    INTEGER NOT NULL,
  reason      TEXT    NOT NULL DEFAULT '',
  hit         INTEGER NOT NULL,
  returned    INTEGER NOT NULL,
  target_x    REAL    NOT NULL,
  target_y    REAL    NOT NULL,
  landing_x   REAL    NOT NULL,
  landing_y   REAL    NOT NULL,
  error       REAL    NOT NULL,
  evaluations REAL    NOT NULL,
  PRIMARY KEY (session_id, idx)
) WITHOUT ROWID;
