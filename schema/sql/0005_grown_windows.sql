-- Schema version 5: error-targeted windows and runs that grow (docs/schema.md, "Windows and
-- segments"). Self-contained: it needs only 0001.

-- The window of a targeted run: measure_steps is the window measured (the minimum until the run
-- is complete), max_measure_steps the cap, target_error the target as text
-- ("Phi=0.03,sigma_plus=0.02", relative standard errors), target_met whether every target was
-- met (0: the run reached the cap first). All NULL for a fixed window.
ALTER TABLE runs ADD COLUMN max_measure_steps INTEGER;
ALTER TABLE runs ADD COLUMN target_error TEXT;
ALTER TABLE runs ADD COLUMN target_met INTEGER CHECK (target_met IN (0, 1));

-- One row per completion of a run: the first window, then each time a longer window (or a
-- tighter target) continued it from its final state. A run made in one go has one segment.
CREATE TABLE run_segments (
  run           INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  segment       INTEGER NOT NULL,  -- 1, 2, ...
  first_step    INTEGER NOT NULL,  -- where the segment started (0 for the first)
  last_step     INTEGER NOT NULL,  -- the run's step count at its end
  measure_steps INTEGER NOT NULL,  -- the window measured at its end
  target_error  TEXT,              -- the target it was run for (NULL: a fixed window)
  target_met    INTEGER CHECK (target_met IN (0, 1)),
  code_version  TEXT NOT NULL,
  finished_at   TEXT NOT NULL,     -- ISO 8601 UTC
  PRIMARY KEY (run, segment)
) WITHOUT ROWID;

-- The checkpoint of a complete run is its final state, kept so that the run can grow: taken
-- before the end of the window closes the open collisions, so that continuing from it is
-- bit-identical to a run made in one go. final = 0: the latest checkpoint of an unfinished run.
ALTER TABLE checkpoints ADD COLUMN final INTEGER NOT NULL DEFAULT 0 CHECK (final IN (0, 1));
