-- Schema version 8: collision rows of half the size, and the per-run aggregates that the SQL
-- users' commonest questions read (docs/schema.md, `collisions`). Self-contained: it needs 0001
-- and 0002.
--
-- A run keeps its collisions in one of two tables, by record.collision_precision (a column of
-- runs): `collision_rows` (single, the default) holds every real value as the bits of its
-- float32 rounding in a 4-byte INTEGER, the unit normal k = (cos phi, sin phi) as its angle phi,
-- and the contact's length in steps; `collision_rows_double` (double) is the table `collisions`
-- of the versions before, renamed, with every value a REAL. The view `collisions` shows both
-- with the columns and units of before; theta is derived there. collision_rows is keyed by
-- (run, collision_id) and needs no index; the double table keeps a campaign database's
-- collisions_by_run (campaign_indexes.sql), and nothing reads collisions_by_theta, dropped here.

DROP VIEW IF EXISTS collision_roughness_by_angle;
DROP VIEW IF EXISTS collision_roughness_by_run;
DROP VIEW IF EXISTS collisions_derived;
DROP INDEX IF EXISTS collisions_by_theta;
ALTER TABLE collisions RENAME TO collision_rows_double;

ALTER TABLE runs ADD COLUMN collision_precision TEXT NOT NULL DEFAULT 'double'
  CHECK (collision_precision IN ('single', 'double'));

CREATE TABLE collision_rows (
  run           INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  collision_id  INTEGER NOT NULL,     -- in the order the engine closed the collisions
  i             INTEGER NOT NULL,     -- particle indices, i < j
  j             INTEGER NOT NULL,
  first_step    INTEGER NOT NULL,     -- first overlapping step
  contact_steps INTEGER NOT NULL,     -- last_step - first_step + 1
  pre_phi       INTEGER NOT NULL,     -- float32 bits of atan2(pre_ky, pre_kx) [rad]
  pre_xi_n      INTEGER NOT NULL,     -- float32 bits [a/t]
  pre_xi_t      INTEGER NOT NULL,     -- float32 bits [a/t]
  post_phi      INTEGER,              -- float32 bits; NULL when complete = 0
  post_xi_n     INTEGER,
  post_xi_t     INTEGER,
  max_overlap   INTEGER NOT NULL,     -- float32 bits [a]
  interference  INTEGER NOT NULL,     -- n_int
  complete      INTEGER NOT NULL CHECK (complete IN (0, 1)),
  -- A run's rows lie together in engine order: a query of one run reads them and no other's,
  -- without an index (none is kept while rows go in, in a run store or a merge).
  PRIMARY KEY (run, collision_id)
) WITHOUT ROWID;

-- The value of a float32's bits b: sign * (1 + m / 2^23) * 2^(e - 127) for e = (b >> 23) & 255,
-- m = b & 0x7fffff (subnormals: sign * m * 2^-149), exact in double precision.
CREATE VIEW collisions AS
SELECT collision_id, run, i, j, first_step, last_step,
       cos(pre_phi) AS pre_kx, sin(pre_phi) AS pre_ky, pre_xi_n, pre_xi_t,
       cos(post_phi) AS post_kx, sin(post_phi) AS post_ky, post_xi_n, post_xi_t,
       max_overlap, interference, complete,
       CASE WHEN pre_xi_n > 0 THEN atan(abs(pre_xi_t) / pre_xi_n) END AS theta
FROM (
  SELECT collision_id, run, i, j, first_step, first_step + contact_steps - 1 AS last_step,
    CASE WHEN ((pre_phi >> 23) & 255) = 0 THEN (1 - 2 * (pre_phi < 0)) * (pre_phi & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (pre_phi < 0)) * ((pre_phi & 8388607) + 8388608) * pow(2.0, ((pre_phi >> 23) & 255) - 150) END AS pre_phi,
    CASE WHEN ((pre_xi_n >> 23) & 255) = 0 THEN (1 - 2 * (pre_xi_n < 0)) * (pre_xi_n & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (pre_xi_n < 0)) * ((pre_xi_n & 8388607) + 8388608) * pow(2.0, ((pre_xi_n >> 23) & 255) - 150) END AS pre_xi_n,
    CASE WHEN ((pre_xi_t >> 23) & 255) = 0 THEN (1 - 2 * (pre_xi_t < 0)) * (pre_xi_t & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (pre_xi_t < 0)) * ((pre_xi_t & 8388607) + 8388608) * pow(2.0, ((pre_xi_t >> 23) & 255) - 150) END AS pre_xi_t,
    CASE WHEN ((post_phi >> 23) & 255) = 0 THEN (1 - 2 * (post_phi < 0)) * (post_phi & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (post_phi < 0)) * ((post_phi & 8388607) + 8388608) * pow(2.0, ((post_phi >> 23) & 255) - 150) END AS post_phi,
    CASE WHEN ((post_xi_n >> 23) & 255) = 0 THEN (1 - 2 * (post_xi_n < 0)) * (post_xi_n & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (post_xi_n < 0)) * ((post_xi_n & 8388607) + 8388608) * pow(2.0, ((post_xi_n >> 23) & 255) - 150) END AS post_xi_n,
    CASE WHEN ((post_xi_t >> 23) & 255) = 0 THEN (1 - 2 * (post_xi_t < 0)) * (post_xi_t & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (post_xi_t < 0)) * ((post_xi_t & 8388607) + 8388608) * pow(2.0, ((post_xi_t >> 23) & 255) - 150) END AS post_xi_t,
    CASE WHEN ((max_overlap >> 23) & 255) = 0 THEN (1 - 2 * (max_overlap < 0)) * (max_overlap & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (max_overlap < 0)) * ((max_overlap & 8388607) + 8388608) * pow(2.0, ((max_overlap >> 23) & 255) - 150) END AS max_overlap,
    interference, complete
  FROM collision_rows
)
UNION ALL
SELECT collision_id, run, i, j, first_step, last_step, pre_kx, pre_ky, pre_xi_n, pre_xi_t,
       post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, complete, theta
FROM collision_rows_double;

-- As in 0001, over the view.
CREATE VIEW collisions_derived AS
SELECT c.collision_id, c.run, c.i, c.j, c.first_step, c.last_step,
       c.last_step - c.first_step + 1 AS contact_steps,
       c.pre_kx, c.pre_ky, c.pre_xi_n, c.pre_xi_t,
       c.post_kx, c.post_ky, c.post_xi_n, c.post_xi_t,
       c.max_overlap, c.interference, c.complete,
       c.theta,
       CASE WHEN c.pre_xi_n > 0 THEN 0 ELSE 1 END AS theta_undefined,
       CASE WHEN c.complete = 1 AND c.pre_xi_t <> 0 THEN -c.post_xi_t / c.pre_xi_t END AS beta
FROM collisions AS c;

-- Where a run's rows lie (collision_id from first to last, contiguous) and the span of their
-- first_step: written when the run completes and by merge, so that a reader of one run of a
-- campaign database reads its rows and nothing else.
CREATE TABLE collision_ranges (
  run                INTEGER PRIMARY KEY REFERENCES runs (run) ON DELETE CASCADE,
  collisions         INTEGER NOT NULL,
  first_collision_id INTEGER NOT NULL,
  last_collision_id  INTEGER NOT NULL,
  first_step_min     INTEGER NOT NULL,
  first_step_max     INTEGER NOT NULL
);

-- The robust roughness estimators of 0002, materialised per run when the run completes (and
-- copied by merge): 30 bins of 3 degrees of theta, and the whole run.
CREATE TABLE roughness_by_angle (
  run             INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  bin             INTEGER NOT NULL,
  theta_lower     REAL NOT NULL,
  theta_upper     REAL NOT NULL,
  beta_samples    INTEGER NOT NULL,
  beta_mean       REAL,
  beta_regression REAL,
  beta_median     REAL,
  PRIMARY KEY (run, bin)
) WITHOUT ROWID;

CREATE TABLE roughness_by_run (
  run           INTEGER PRIMARY KEY REFERENCES runs (run) ON DELETE CASCADE,
  beta_samples  INTEGER NOT NULL,
  beta_mean     REAL,
  beta_weighted REAL,
  beta_median   REAL
);

-- The stores written before: their rows are in collision_rows_double, aggregated here once by
-- the views' former definitions.
INSERT INTO collision_ranges
SELECT run, count(*), min(collision_id), max(collision_id), min(first_step), max(first_step)
FROM collision_rows_double GROUP BY run;

INSERT INTO roughness_by_angle
WITH b AS (
  SELECT run, min(CAST(theta * 30 / 1.5707963267948966 AS INTEGER), 29) AS bin,
         -post_xi_t / pre_xi_t AS beta, pre_xi_t, post_xi_t
  FROM collision_rows_double
  WHERE theta IS NOT NULL AND complete = 1 AND pre_xi_t <> 0
), ranked AS (
  SELECT run, bin, beta,
         row_number() OVER (PARTITION BY run, bin ORDER BY beta) AS k,
         count(*) OVER (PARTITION BY run, bin) AS n
  FROM b
), medians AS (
  SELECT run, bin, avg(beta) AS beta_median FROM ranked
  WHERE k IN ((n + 1) / 2, (n + 2) / 2) GROUP BY run, bin
)
SELECT b.run, b.bin,
       b.bin * 1.5707963267948966 / 30, (b.bin + 1) * 1.5707963267948966 / 30,
       count(*), avg(b.beta),
       -sum(b.post_xi_t * b.pre_xi_t) / sum(b.pre_xi_t * b.pre_xi_t),
       m.beta_median
FROM b JOIN medians AS m ON m.run = b.run AND m.bin = b.bin
GROUP BY b.run, b.bin;

INSERT INTO roughness_by_run
WITH b AS (
  SELECT run, -post_xi_t / pre_xi_t AS beta, pre_xi_t, post_xi_t
  FROM collision_rows_double WHERE complete = 1 AND pre_xi_t <> 0
), ranked AS (
  SELECT run, beta, row_number() OVER (PARTITION BY run ORDER BY beta) AS k,
         count(*) OVER (PARTITION BY run) AS n
  FROM b
), medians AS (
  SELECT run, avg(beta) AS beta_median FROM ranked
  WHERE k IN ((n + 1) / 2, (n + 2) / 2) GROUP BY run
)
SELECT b.run, count(*), avg(b.beta),
       -sum(b.post_xi_t * b.pre_xi_t) / sum(b.pre_xi_t * b.pre_xi_t), m.beta_median
FROM b JOIN medians AS m ON m.run = b.run
GROUP BY b.run;

-- The views of 0002 with their columns as before, now over the per-run tables.
CREATE VIEW collision_roughness_by_angle AS
SELECT run, bin, theta_lower, theta_upper, beta_samples, beta_mean, beta_regression, beta_median
FROM roughness_by_angle;

CREATE VIEW collision_roughness_by_run AS
SELECT run, beta_samples, beta_mean, beta_weighted, beta_median FROM roughness_by_run;
