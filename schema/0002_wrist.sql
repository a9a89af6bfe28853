-- 0002: the robot that plays (issue 15, MODEL §8). Every match and training session keeps its
-- robot's name and full description (the JSON of docs/api.md's Robot, as GET /api/robots gives
-- it), and every strike and training ball the racket face's planned angles. Rows written before this migration were
-- played by the paper's robot: name 'paper', description NULL (the named robot's, filled in when
-- read), angles 0.

ALTER TABLE matches ADD COLUMN robot TEXT NOT NULL DEFAULT 'paper';
ALTER TABLE matches ADD COLUMN robot_description TEXT;            -- Robot JSON, or NULL

ALTER TABLE training_sessions ADD COLUMN robot TEXT NOT NULL DEFAULT 'paper';
ALTER TABLE training_sessions ADD COLUMN robot_description TEXT;  -- Robot JSON, or NULL

ALTER TABLE strikes ADD COLUMN yaw   REAL NOT NULL DEFAULT 0;     -- ψ of the planned strike [rad]
ALTER TABLE strikes ADD COLUMN pitch REAL NOT NULL DEFAULT 0;     -- θ [rad]

ALTER TABLE training_balls ADD COLUMN yaw   REAL NOT NULL DEFAULT 0;  -- ψ of the played strike
ALTER TABLE training_balls ADD COLUMN pitch REAL NOT NULL DEFAULT 0;  -- θ [rad]
