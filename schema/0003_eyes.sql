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
ALTER TABLE matches ADD COLUMN losses_infeasible INTEGER;        -- the summary's robot_losses
ALTER TABLE matches ADD COLUMN losses_missed     INTEGER;
ALTER TABLE matches ADD COLUMN losses_out        INTEGER;
ALTER TABLE matches ADD COLUMN losses_net        INTEGER;
ALTER TABLE matches ADD COLUMN median_position_error REAL;       -- at the strike [m]
ALTER TABLE matches ADD COLUMN median_velocity_error REAL;       -- [m/s]
ALTER TABLE matches ADD COLUMN median_spin_error     REAL;       -- [rad/s]
ALTER TABLE matches ADD COLUMN median_plans          REAL;       -- plans per rally strike

ALTER TABLE training_sessions ADD COLUMN sensing TEXT NOT NULL DEFAULT 'state'
  CHECK (sensing IN ('camera', 'state'));
ALTER TABLE training_sessions ADD COLUMN camera TEXT;
ALTER TABLE training_sessions ADD COLUMN median_position_error REAL;
ALTER TABLE training_sessions ADD COLUMN median_velocity_error REAL;
ALTER TABLE training_sessions ADD COLUMN median_spin_error     REAL;

ALTER TABLE strikes ADD COLUMN frames INTEGER NOT NULL DEFAULT 0;  -- camera frames behind it
ALTER TABLE strikes ADD COLUMN plans  INTEGER NOT NULL DEFAULT 1;  -- plans made for it
ALTER TABLE strikes ADD COLUMN position_error REAL;                -- estimate at the strike [m]
ALTER TABLE strikes ADD COLUMN velocity_error REAL;                -- [m/s]
ALTER TABLE strikes ADD COLUMN spin_error     REAL;                -- [rad/s]

ALTER TABLE training_balls ADD COLUMN frames INTEGER NOT NULL DEFAULT 0;
ALTER TABLE training_balls ADD COLUMN plans  INTEGER NOT NULL DEFAULT 1;
ALTER TABLE training_balls ADD COLUMN position_error REAL;
ALTER TABLE training_balls ADD COLUMN velocity_error REAL;
ALTER TABLE training_balls ADD COLUMN spin_error     REAL;
