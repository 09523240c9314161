-- Applied by merge_store to a campaign database (the store SQL users query): the index of the
-- collisions. A run file, written while the engine runs, has none: keeping it up to date or
-- building it at the end would cost the run about as much as writing the rows (docs/schema.md,
-- Indexes). Building the unique index also proves that no collision was stored twice. Its keys
-- arrive nearly in order (runs one after the other, each in time order), so keeping it while
-- rows go in costs little; an index on theta, whose keys arrive in random order, made merges
-- four times slower and nothing read it: a campaign database of an older spinshear loses it.
CREATE UNIQUE INDEX IF NOT EXISTS collisions_by_run ON collisions (run, first_step, i, j);
DROP INDEX IF EXISTS collisions_by_theta;
