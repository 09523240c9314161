-- spinshear store, schema version 11: the sums behind the collision statistics of `tables`,
-- `fit` and `report` (physics.md §7–8), materialised per run.
--
-- A run writes them when it completes, in the one pass over its rows that also writes
-- collision_ranges and the roughness tables; merge copies them (and sums the rows of a run that
-- has none). They are kept for one binning, the analysis's default: 30 bins of theta over
-- [0, pi/2] and 16 equal spans of first_step. A reader asking for another binning, or reading a
-- run without them (a store written before, whose tables stay empty here), sums the rows
-- instead, to the same bits (docs/schema.md, "The collision sums"). Rows that would hold only
-- zeros are not stored.

-- One row per complete run: the binning and the run's counts.
CREATE TABLE collision_sums (
  run             INTEGER PRIMARY KEY REFERENCES runs (run) ON DELETE CASCADE,
  theta_bins      INTEGER NOT NULL,
  time_blocks     INTEGER NOT NULL,
  collisions      INTEGER NOT NULL,
  undefined_angle INTEGER NOT NULL,  -- pre_xi_n <= 0: theta NULL
  incomplete      INTEGER NOT NULL   -- the window ended first: no post state
);

-- Per theta bin: collisions with theta in the bin, those with beta defined, and beta's mean and
-- sum of squared deviations from it (two passes over the bin's values).
CREATE TABLE collision_angle_sums (
  run             INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  bin             INTEGER NOT NULL,
  angle_count     INTEGER NOT NULL,
  roughness_count INTEGER NOT NULL,
  roughness_mean  REAL,
  roughness_m2    REAL,
  PRIMARY KEY (run, bin)
) WITHOUT ROWID;

-- Per time block and theta bin: the counts, sum beta, sum post_xi_t * pre_xi_t and
-- sum pre_xi_t^2 over the collisions with beta defined.
CREATE TABLE collision_block_sums (
  run             INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  block           INTEGER NOT NULL,
  bin             INTEGER NOT NULL,
  angle_count     INTEGER NOT NULL,
  roughness_count INTEGER NOT NULL,
  roughness_sum   REAL,
  slip_product    REAL,
  slip_squared    REAL,
  PRIMARY KEY (run, block, bin)
) WITHOUT ROWID;

-- Per time block: collisions by n_int (every row).
CREATE TABLE collision_block_interference (
  run          INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  block        INTEGER NOT NULL,
  interference INTEGER NOT NULL,
  collisions   INTEGER NOT NULL,
  PRIMARY KEY (run, block, interference)
) WITHOUT ROWID;

-- Per theta bin, the histogram of beta that gives its median: cell 0 below -2, cells 1..800 of
-- width 1/200 from -2, cell 801 at 2 and above.
CREATE TABLE collision_roughness_cells (
  run        INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  bin        INTEGER NOT NULL,
  cell       INTEGER NOT NULL,
  collisions INTEGER NOT NULL,
  PRIMARY KEY (run, bin, cell)
) WITHOUT ROWID;
