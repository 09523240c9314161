-- spinshear store, schema version 1: the tables, indexes and views of a run store.
--
-- Applied by schema::Store in one transaction, which also sets PRAGMA application_id and
-- PRAGMA user_version = 1. Reduced units throughout (a = m = kappa = 1, t_col = 1); every
-- column, its unit and its meaning are in docs/schema.md. A later version adds a file
-- NNNN_name.sql that migrates a version NNNN-1 store; this file never changes again.
--
-- Raw measurements are stored; derived quantities are views. The one derived column is
-- collisions.theta, computed at insert so that it can be indexed and read without SQLite's
-- optional math functions.

-- One row per run: the parameters as given and as realised, and the run's bookkeeping.
CREATE TABLE runs (
  run                       INTEGER PRIMARY KEY,  -- key of the run inside this file
  run_id                    TEXT NOT NULL UNIQUE, -- RunSpec::id(): hash of canonical
  canonical                 TEXT NOT NULL,        -- RunSpec::canonical(): the identity
  N                         INTEGER NOT NULL,
  nu                        REAL NOT NULL,        -- realised area fraction N pi a^2 / L^2
  nu_requested              REAL NOT NULL,
  mu                        REAL NOT NULL,
  gamma_dot                 REAL NOT NULL,        -- [1/t]
  tau                       REAL NOT NULL,        -- tau~ [1/t^2]
  tau_scaled                REAL,                 -- tau~ / gamma_dot^2; NULL when gamma_dot = 0
  torque_given_as           TEXT NOT NULL CHECK (torque_given_as IN ('tau', 'tau_scaled')),
  box                       REAL NOT NULL,        -- L [a]
  dt                        REAL NOT NULL,        -- [t]
  seed                      TEXT NOT NULL,        -- decimal: a 64-bit unsigned seed
  replica                   INTEGER NOT NULL,
  friction_rule             TEXT NOT NULL CHECK (friction_rule IN ('capped', 'sign')),
  velocity_noise            REAL NOT NULL,        -- [a/t]
  warmup_steps              INTEGER NOT NULL,
  measure_steps             INTEGER NOT NULL,
  sample_interval           INTEGER NOT NULL,     -- steps between samples
  gr_interval               INTEGER NOT NULL,     -- samples between g(r) evaluations; 0 = none
  overlap_limit             REAL NOT NULL,        -- [a]
  gr_range                  REAL NOT NULL,        -- [a]
  gr_bin_width              REAL NOT NULL,        -- [a]
  g0_fit_width              REAL NOT NULL,        -- w [a]
  profile_bin_width         REAL NOT NULL,        -- [a]
  record_collisions         INTEGER NOT NULL CHECK (record_collisions IN (0, 1)),
  record_samples            INTEGER NOT NULL CHECK (record_samples IN (0, 1)),
  record_gr                 INTEGER NOT NULL CHECK (record_gr IN (0, 1)),
  status                    TEXT NOT NULL
                            CHECK (status IN ('running', 'interrupted', 'failed', 'complete')),
  error                     TEXT,                 -- why the run failed
  code_version              TEXT NOT NULL,        -- of the latest session
  host                      TEXT NOT NULL,        -- of the latest session
  started_at                TEXT NOT NULL,        -- ISO 8601 UTC, first session
  finished_at               TEXT,                 -- ISO 8601 UTC
  sessions                  INTEGER NOT NULL,     -- processes that worked on the run
  steps                     INTEGER NOT NULL,     -- steps committed (last checkpoint or end)
  wall_seconds              REAL NOT NULL,        -- wall clock of the committed work
  particle_steps_per_second REAL,
  neighbour_builds          INTEGER
);

-- Block-average estimate of every observable of engine::Observable, plus g0.
CREATE TABLE summaries (
  run              INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  observable       TEXT NOT NULL,   -- engine::name(Observable) or 'g0'
  unit             TEXT NOT NULL,   -- engine::unit(Observable): 'm/t^2', 'm/t^3', 'a^2/t^2', '1/t', '1'
  mean             REAL,
  stderr           REAL,            -- standard error of the mean at the chosen block length
  samples          INTEGER NOT NULL,
  blocks           INTEGER NOT NULL,
  block_length     INTEGER NOT NULL,  -- samples per block
  correlation_time REAL,            -- integrated, in samples
  converged        INTEGER NOT NULL CHECK (converged IN (0, 1)),
  PRIMARY KEY (run, observable)
) WITHOUT ROWID;

-- The scalars of a run's summary that are not block estimates.
CREATE TABLE run_results (
  run               INTEGER PRIMARY KEY REFERENCES runs (run) ON DELETE CASCADE,
  samples           INTEGER NOT NULL,  -- samples in the window
  gr_samples        INTEGER NOT NULL,  -- g(r) evaluations
  max_overlap       REAL NOT NULL,     -- largest overlap at any sample [a]
  profile_deviation REAL NOT NULL,     -- rms (v_x(y) - affine) / (gamma_dot L / 2)
  collisions        INTEGER NOT NULL   -- rows in collisions
);

-- The observables' time series: one row per sample of the window.
CREATE TABLE samples (
  run                     INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  step                    INTEGER NOT NULL,
  time                    REAL NOT NULL,  -- [t]
  strain                  REAL NOT NULL,
  max_overlap             REAL NOT NULL,  -- [a]
  sigma_xx_kinetic        REAL,
  sigma_xy_kinetic        REAL,
  sigma_yx_kinetic        REAL,
  sigma_yy_kinetic        REAL,
  sigma_xx_contact        REAL,
  sigma_xy_contact        REAL,
  sigma_yx_contact        REAL,
  sigma_yy_contact        REAL,
  sigma_plus              REAL,
  sigma_minus             REAL,
  sigma_plus_kinetic      REAL,
  sigma_plus_contact      REAL,
  sigma_minus_kinetic     REAL,
  sigma_minus_contact     REAL,
  pressure                REAL,
  pressure_kinetic        REAL,
  pressure_contact        REAL,
  T_t                     REAL,
  T_r                     REAL,
  omega_mean              REAL,
  R                       REAL,
  Phi                     REAL,
  dissipation             REAL,
  Z                       REAL,
  energy_balance_residual REAL,
  spin_balance_residual   REAL,
  PRIMARY KEY (run, step)
) WITHOUT ROWID;

-- Every collision that started inside the measurement window (physics.md section 7).
CREATE TABLE collisions (
  collision_id INTEGER PRIMARY KEY,  -- in the order the engine closed the collisions
  run          INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  i            INTEGER NOT NULL,     -- particle indices, i < j
  j            INTEGER NOT NULL,
  first_step   INTEGER NOT NULL,     -- first overlapping step
  last_step    INTEGER NOT NULL,     -- last overlapping step
  pre_kx       REAL NOT NULL,        -- unit normal k (from i to j) at first_step
  pre_ky       REAL NOT NULL,
  pre_xi_n     REAL NOT NULL,        -- xi . k [a/t], > 0 while approaching
  pre_xi_t     REAL NOT NULL,        -- xi . t, t = z x k [a/t]
  post_kx      REAL,                 -- at last_step + 1; NULL when complete = 0
  post_ky      REAL,
  post_xi_n    REAL,
  post_xi_t    REAL,                 -- along t' = z x k'
  max_overlap  REAL NOT NULL,        -- [a]
  interference INTEGER NOT NULL,     -- n_int
  complete     INTEGER NOT NULL CHECK (complete IN (0, 1)),  -- 0: the window ended first
  theta        REAL                  -- atan(|pre_xi_t| / pre_xi_n) in [0, pi/2]; NULL when pre_xi_n <= 0
);
-- The indexes of collisions (collisions_by_run, collisions_by_theta) are in
-- campaign_indexes.sql: built when runs are merged into a campaign database, because keeping
-- them up to date would cost the running engine more than the rows themselves.

-- The time-averaged pair distribution: raw counts and g(r).
CREATE TABLE pair_distribution (
  run   INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  bin   INTEGER NOT NULL,
  r     REAL NOT NULL,     -- bin centre [a]
  count INTEGER NOT NULL,  -- pairs in the bin, summed over gr_samples evaluations
  g     REAL NOT NULL,     -- count / ideal-gas count
  PRIMARY KEY (run, bin)
) WITHOUT ROWID;

-- Time-averaged profiles across y (full width in x).
CREATE TABLE profiles (
  run               INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  bin               INTEGER NOT NULL,
  y                 REAL NOT NULL,  -- bin centre [a]
  velocity_x        REAL NOT NULL,  -- [a/t]
  affine_velocity_x REAL NOT NULL,  -- gamma_dot (y - L/2) [a/t]
  omega             REAL NOT NULL,  -- [1/t]
  nu                REAL NOT NULL,  -- area fraction in the bin
  PRIMARY KEY (run, bin)
) WITHOUT ROWID;

-- The latest exact engine state of an unfinished run; removed when the run completes.
CREATE TABLE checkpoints (
  run               INTEGER PRIMARY KEY REFERENCES runs (run) ON DELETE CASCADE,
  step              INTEGER NOT NULL,
  saved_at          TEXT NOT NULL,     -- ISO 8601 UTC
  last_collision_id INTEGER NOT NULL,  -- largest collision_id of the run when saved (0: none)
  samples           INTEGER NOT NULL,  -- sample rows of the run when saved
  engine_state      BLOB NOT NULL      -- engine::save_checkpoint bytes
);

-- Collisions with the impact angle and the roughness (physics.md section 7).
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

-- Every summary in Bagnold units: stresses / (m gamma_dot^2), powers / (m gamma_dot^3),
-- temperatures / (a gamma_dot)^2, rates / gamma_dot; NULL when gamma_dot = 0.
CREATE VIEW summaries_bagnold AS
WITH scaled AS (
  SELECT s.*,
         CASE WHEN r.gamma_dot > 0 THEN
           CASE s.unit
             WHEN 'm/t^2' THEN 1.0 / (r.gamma_dot * r.gamma_dot)
             WHEN 'm/t^3' THEN 1.0 / (r.gamma_dot * r.gamma_dot * r.gamma_dot)
             WHEN 'a^2/t^2' THEN 1.0 / (r.gamma_dot * r.gamma_dot)
             WHEN '1/t' THEN 1.0 / r.gamma_dot
             WHEN '1' THEN 1.0
           END
         END AS scale
  FROM summaries AS s JOIN runs AS r ON r.run = s.run
)
SELECT run, observable, unit, mean, stderr, samples, blocks, converged, scale,
       mean * scale AS mean_tilde, stderr * scale AS stderr_tilde
FROM scaled;

-- One row per run with the usual normalised results (physics.md section 6).
CREATE VIEW runs_bagnold AS
SELECT r.run, r.run_id, r.N, r.nu, r.nu_requested, r.mu, r.gamma_dot, r.tau, r.tau_scaled,
       r.box, r.replica, r.status,
       max(CASE b.observable WHEN 'sigma_plus' THEN b.mean_tilde END) AS sigma_plus_tilde,
       max(CASE b.observable WHEN 'sigma_plus' THEN b.stderr_tilde END) AS sigma_plus_tilde_stderr,
       max(CASE b.observable WHEN 'sigma_minus' THEN b.mean_tilde END) AS sigma_minus_tilde,
       max(CASE b.observable WHEN 'sigma_minus' THEN b.stderr_tilde END) AS sigma_minus_tilde_stderr,
       max(CASE b.observable WHEN 'sigma_plus_kinetic' THEN b.mean_tilde END) AS sigma_plus_kinetic_tilde,
       max(CASE b.observable WHEN 'sigma_plus_kinetic' THEN b.stderr_tilde END) AS sigma_plus_kinetic_tilde_stderr,
       max(CASE b.observable WHEN 'sigma_plus_contact' THEN b.mean_tilde END) AS sigma_plus_contact_tilde,
       max(CASE b.observable WHEN 'sigma_plus_contact' THEN b.stderr_tilde END) AS sigma_plus_contact_tilde_stderr,
       max(CASE b.observable WHEN 'sigma_minus_contact' THEN b.mean_tilde END) AS sigma_minus_contact_tilde,
       max(CASE b.observable WHEN 'sigma_minus_contact' THEN b.stderr_tilde END) AS sigma_minus_contact_tilde_stderr,
       max(CASE b.observable WHEN 'pressure' THEN b.mean_tilde END) AS p_tilde,
       max(CASE b.observable WHEN 'pressure' THEN b.stderr_tilde END) AS p_tilde_stderr,
       max(CASE b.observable WHEN 'pressure_contact' THEN b.mean_tilde END) AS p_contact_tilde,
       max(CASE b.observable WHEN 'pressure_contact' THEN b.stderr_tilde END) AS p_contact_tilde_stderr,
       max(CASE b.observable WHEN 'Phi' THEN b.mean_tilde END) AS Phi_tilde,
       max(CASE b.observable WHEN 'Phi' THEN b.stderr_tilde END) AS Phi_tilde_stderr,
       max(CASE b.observable WHEN 'dissipation' THEN b.mean_tilde END) AS D_tilde,
       max(CASE b.observable WHEN 'dissipation' THEN b.stderr_tilde END) AS D_tilde_stderr,
       max(CASE b.observable WHEN 'T_t' THEN b.mean_tilde END) AS T_t_tilde,
       max(CASE b.observable WHEN 'T_t' THEN b.stderr_tilde END) AS T_t_tilde_stderr,
       max(CASE b.observable WHEN 'T_r' THEN b.mean_tilde END) AS T_r_tilde,
       max(CASE b.observable WHEN 'T_r' THEN b.stderr_tilde END) AS T_r_tilde_stderr,
       max(CASE b.observable WHEN 'R' THEN b.mean_tilde END) AS r,
       max(CASE b.observable WHEN 'R' THEN b.stderr_tilde END) AS r_stderr,
       max(CASE b.observable WHEN 'Z' THEN b.mean END) AS Z,
       max(CASE b.observable WHEN 'g0' THEN b.mean END) AS g0,
       max(CASE b.observable WHEN 'g0' THEN b.stderr END) AS g0_stderr,
       r.g0_fit_width,
       (SELECT x.max_overlap FROM run_results AS x WHERE x.run = r.run) AS max_overlap,
       (SELECT x.profile_deviation FROM run_results AS x WHERE x.run = r.run) AS profile_deviation
FROM runs AS r LEFT JOIN summaries_bagnold AS b ON b.run = r.run
GROUP BY r.run;
