-- PostgreSQL's 0003_eyes.sql (issue 20): schema/0003_eyes.sql in PostgreSQL's types, with the same
-- tables, columns, column order, keys and checks (BIGINT for INTEGER, DOUBLE PRECISION for REAL, an
-- identity column for INTEGER PRIMARY KEY). postgres_schema_test checks that the two stay alike.
--
-- 0003: the robot's eyes (issue 16, MODEL §9). Every match and training session keeps how its
-- robot sensed the incoming ball ('camera': frames and a filter; 'state': the ball's state read
-- directly) and its camera (the JSON {"hz", "sigma", "latency"}, NULL in state sensing); every
-- strike and training ball how many camera frames and plans were behind it and the error of the
-- estimate it struck from at the strike (NULL when no plan was committed). `observed` keeps that
-- estimate, as before. A match's summary adds the robot's rally points lost by cause and the
-- median estimate errors and plans per strike (NULL until the match is over). Rows written
-- before this migration were state-sensed: 'state', no camera, no frames, one plan, no errors.

ALTER TABLE matches ADD COLUMN sensing TEXT NOT NULL DEFAULT 'state'
  CHECK (sensing IN ('camera', 'state'));
ALTER TABLE matches ADD COLUMN camera TEXT;                      -- {"hz", "sigma", "latency"}
ALTER TABLE matches ADD COLUMN losses_infeasible BIGINT;        -- the summary's robot_losses
ALTER TABLE matches ADD COLUMN losses_missed     BIGINT;
ALTER TABLE matches ADD COLUMN losses_out        BIGINT;
ALTER TABLE matches ADD COLUMN losses_net        BIGINT;
ALTER TABLE matches ADD COLUMN median_position_error DOUBLE PRECISION;       -- at the strike [m]
ALTER TABLE matches ADD COLUMN median_velocity_error DOUBLE PRECISION;       -- [m/s]
ALTER TABLE matches ADD COLUMN median_spin_error     DOUBLE PRECISION;       -- [rad/s]
ALTER TABLE matches ADD COLUMN median_plans          DOUBLE PRECISION;  -- plans per rally strike

ALTER TABLE training_sessions ADD COLUMN sensing TEXT NOT NULL DEFAULT 'state'
  CHECK (sensing IN ('camera', 'state'));
ALTER TABLE training_sessions ADD COLUMN camera TEXT;
ALTER TABLE training_sessions ADD COLUMN median_position_error DOUBLE PRECISION;
ALTER TABLE training_sessions ADD COLUMN median_velocity_error DOUBLE PRECISION;
ALTER TABLE training_sessions ADD COLUMN median_spin_error     DOUBLE PRECISION;

ALTER TABLE strikes ADD COLUMN frames BIGINT NOT NULL DEFAULT 0;  -- camera frames behind it
ALTER TABLE strikes ADD COLUMN plans  BIGINT NOT NULL DEFAULT 1;  -- plans made for it
ALTER TABLE strikes ADD COLUMN position_error DOUBLE PRECISION;  -- estimate at the strike [m]
ALTER TABLE strikes ADD COLUMN velocity_error DOUBLE PRECISION;                -- [m/s]
ALTER TABLE strikes ADD COLUMN spin_error     DOUBLE PRECISION;                -- [rad/s]

ALTER TABLE training_balls ADD COLUMN frames BIGINT NOT NULL DEFAULT 0;
ALTER TABLE training_balls ADD COLUMN plans  BIGINT NOT NULL DEFAULT 1;
ALTER TABLE training_balls ADD COLUMN position_error DOUBLE PRECISION;
ALTER TABLE training_balls ADD COLUMN velocity_error DOUBLE PRECISION;
ALTER TABLE training_balls ADD COLUMN spin_error     DOUBLE PRECISION;
