-- Applied by merge_store to a campaign database (the store SQL users query). The collisions of
-- the default precision (collision_rows, keyed by (run, collision_id)) need no index: a run's
-- rows lie together. The double-precision rows (collision_rows_double, the table of schema
-- version 6 and before) keep their unique (run, first_step, i, j), which also proves that none is
-- stored twice and marks a campaign database (check_merge_target): its keys arrive nearly in
-- order (runs one after the other, each in time order), so keeping it while rows go in costs
-- little. An index on theta, whose keys arrive in random order, made merges four times slower
-- and nothing read it (docs/schema.md, Indexes).
CREATE UNIQUE INDEX IF NOT EXISTS collisions_by_run ON collision_rows_double (run, first_step, i, j);
