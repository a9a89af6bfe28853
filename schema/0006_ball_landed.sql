-- 0006: whether a training ball's return came down (issue 18). A hit can go into the net and
-- never land; until now such a ball was stored with landing (0, 0) and error 0, read back as a
-- landing. `landed` is 1 when landing_x/landing_y/error hold the return's landing, 0 when the
-- ball was not hit or never came down (those columns are then 0 and meaningless). Rows stored
-- before this migration have NULL: for them a hit is read as landed, as it was.
ALTER TABLE training_balls ADD COLUMN landed INTEGER CHECK (landed IN (0, 1));
