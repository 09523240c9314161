-- Applied by merge_store to a campaign database (the store SQL users query): the indexes of
-- the collisions. A run file, written while the engine runs, has none: keeping them up to date
-- (theta arrives in random order) or building them at the end would cost the run about as much
-- as writing the rows (docs/schema.md, Indexes). Building the unique index also proves that no
-- collision was stored twice.
CREATE UNIQUE INDEX IF NOT EXISTS collisions_by_run ON collisions (run, first_step, i, j);
CREATE INDEX IF NOT EXISTS collisions_by_theta ON collisions (run, theta);
