-- PostgreSQL's 0002_wrist.sql (issue 20): schema/0002_wrist.sql in PostgreSQL's types, with the
-- same tables, columns, column order, keys and checks (BIGINT for INTEGER, DOUBLE PRECISION for
-- REAL, an identity column for INTEGER PRIMARY KEY). postgres_schema_test checks that the two stay
-- alike.
--
-- 0002: the robot that plays (issue 15, MODEL §8). Every match and training session keeps its
-- robot's name and full description (the JSON of docs/api.md's Robot, as GET /api/robots gives
-- it), and every strike and training ball the racket face's planned angles. Rows written before this migration were
-- played by the paper's robot: name 'paper', description NULL (the named robot's, filled in when
-- read), angles 0.

ALTER TABLE matches ADD COLUMN robot TEXT NOT NULL DEFAULT 'paper';
ALTER TABLE matches ADD COLUMN robot_description TEXT;            -- Robot JSON, or NULL

ALTER TABLE training_sessions ADD COLUMN robot TEXT NOT NULL DEFAULT 'paper';
ALTER TABLE training_sessions ADD COLUMN robot_description TEXT;  -- Robot JSON, or NULL

-- ψ and θ of the planned strike [rad]
ALTER TABLE strikes ADD COLUMN yaw   DOUBLE PRECISION NOT NULL DEFAULT 0;
ALTER TABLE strikes ADD COLUMN pitch DOUBLE PRECISION NOT NULL DEFAULT 0;

-- ψ and θ of the played strike [rad]
ALTER TABLE training_balls ADD COLUMN yaw   DOUBLE PRECISION NOT NULL DEFAULT 0;
ALTER TABLE training_balls ADD COLUMN pitch DOUBLE PRECISION NOT NULL DEFAULT 0;  -- θ [rad]
