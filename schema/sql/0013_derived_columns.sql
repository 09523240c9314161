-- spinshear store, schema version 13: columns that are derived, not stored (docs/schema.md).
-- Self-contained: it needs only the earlier versions.
--
-- collision_rows: the two disks of a collision share one integer, pair = i * N + j (N from
-- runs), which takes 3 bytes where i and j took 2 each (and a header byte each). The view
-- `collisions` shows i = pair / N and j = pair % N, as before.
--
-- samples: 13 of its 36 columns are sums, halves or copies of others, computed by the engine
-- in double precision from the stored ones (measurement.cpp). They move into the view
-- `samples`, which computes them in the same order with the same doubles, so they are equal to
-- the engine's values to the bit; the table sample_rows keeps the other 23. A store written
-- by the engine of version 12 holds exactly these values (checked on all 3.3e6 samples of the
-- seventh fast study), so its migration loses nothing.
--
--   sigma_yx_kinetic = sigma_plus_kinetic = sigma_xy_kinetic    sigma_minus_kinetic = 0
--   sigma_plus_contact = (sigma_yx_contact + sigma_xy_contact) / 2
--   sigma_minus_contact = (sigma_yx_contact - sigma_xy_contact) / 2
--   sigma_plus = sigma_plus_kinetic + sigma_plus_contact
--   sigma_minus = sigma_minus_kinetic + sigma_minus_contact
--   pressure_kinetic = -(sigma_xx_kinetic + sigma_yy_kinetic) / 2, and so pressure_contact
--   pressure = pressure_kinetic + pressure_contact
--   R = gamma_dot / 2 + omega_mean           Phi = sigma_plus gamma_dot + 2 sigma_minus R
--   energy_balance_residual = Phi - dissipation - dissipation_normal

DROP VIEW IF EXISTS collisions_derived;
DROP VIEW IF EXISTS collisions;
DROP TRIGGER IF EXISTS collision_rows_of_a_deleted_run;
ALTER TABLE collision_rows RENAME TO collision_rows_v12;

CREATE TABLE collision_rows (
  row_key        INTEGER PRIMARY KEY,  -- (run - 1) << 32 | collision_id
  pair           INTEGER NOT NULL,     -- i * N + j: the particle indices, i < j
  first_step     INTEGER NOT NULL,     -- first overlapping step
  steps          INTEGER NOT NULL,     -- contact_steps and interference (version 12)
  pre_xi         INTEGER NOT NULL,
  post_xi        INTEGER,
  angles         INTEGER NOT NULL,
  friction_overlap INTEGER NOT NULL,
  spring_normal  INTEGER
);

INSERT INTO collision_rows
SELECT c.row_key, c.i * r.N + c.j, c.first_step, c.steps, c.pre_xi, c.post_xi, c.angles,
       c.friction_overlap, c.spring_normal
FROM runs AS r
JOIN collision_rows_v12 AS c
  ON c.row_key BETWEEN (r.run - 1) << 32 AND ((r.run - 1) << 32) + 4294967295
ORDER BY c.row_key;

DROP TABLE collision_rows_v12;

-- As in version 12: a run deleted takes its rows with it.
CREATE TRIGGER collision_rows_of_a_deleted_run AFTER DELETE ON runs
BEGIN
  DELETE FROM collision_rows
  WHERE row_key BETWEEN (old.run - 1) << 32 AND ((old.run - 1) << 32) + 4294967295;
END;

CREATE TABLE sample_rows (
  run                     INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  step                    INTEGER NOT NULL,
  time                    REAL NOT NULL,  -- [t]
  strain                  REAL NOT NULL,
  max_overlap             REAL NOT NULL,  -- [a]
  sigma_xx_kinetic        REAL,
  sigma_xy_kinetic        REAL,
  sigma_yy_kinetic        REAL,
  sigma_xx_contact        REAL,
  sigma_xy_contact        REAL,
  sigma_yx_contact        REAL,
  sigma_yy_contact        REAL,
  T_t                     REAL,
  T_r                     REAL,
  omega_mean              REAL,
  dissipation             REAL,
  Z                       REAL,
  spin_balance_residual   REAL,
  psi6_local              REAL,
  psi6_global             REAL,
  crystalline_fraction    REAL,
  dissipation_normal      REAL,
  dissipation_halfstep    REAL,
  PRIMARY KEY (run, step)
) WITHOUT ROWID;

INSERT INTO sample_rows
SELECT run, step, time, strain, max_overlap, sigma_xx_kinetic, sigma_xy_kinetic,
       sigma_yy_kinetic, sigma_xx_contact, sigma_xy_contact, sigma_yx_contact, sigma_yy_contact,
       T_t, T_r, omega_mean, dissipation, Z, spin_balance_residual, psi6_local, psi6_global,
       crystalline_fraction, dissipation_normal, dissipation_halfstep
FROM samples
ORDER BY run, step;

DROP TABLE samples;

-- The columns of version 12's table, in its order. Each derived value in the engine's order of
-- operations (x86-64 has no fused multiply-add below x86-64-v3, the build's target).
CREATE VIEW samples AS
SELECT run, step, time, strain, max_overlap,
       sigma_xx_kinetic, sigma_xy_kinetic, sigma_yx_kinetic, sigma_yy_kinetic,
       sigma_xx_contact, sigma_xy_contact, sigma_yx_contact, sigma_yy_contact,
       sigma_plus, sigma_minus, sigma_plus_kinetic, sigma_plus_contact,
       sigma_minus_kinetic, sigma_minus_contact,
       pressure, pressure_kinetic, pressure_contact,
       T_t, T_r, omega_mean, R, Phi, dissipation, Z,
       Phi - dissipation - dissipation_normal AS energy_balance_residual,
       spin_balance_residual, psi6_local, psi6_global, crystalline_fraction,
       dissipation_normal, dissipation_halfstep
FROM (
  SELECT *, sigma_plus * gamma_dot + 2.0 * sigma_minus * R AS Phi
  FROM (
    SELECT *, sigma_plus_kinetic + sigma_plus_contact AS sigma_plus,
           sigma_minus_kinetic + sigma_minus_contact AS sigma_minus,
           pressure_kinetic + pressure_contact AS pressure
    FROM (
      SELECT s.*, r.gamma_dot,
             s.sigma_xy_kinetic AS sigma_yx_kinetic, s.sigma_xy_kinetic AS sigma_plus_kinetic,
             CASE WHEN s.sigma_xy_kinetic IS NOT NULL THEN 0.0 END AS sigma_minus_kinetic,
             0.5 * (s.sigma_yx_contact + s.sigma_xy_contact) AS sigma_plus_contact,
             0.5 * (s.sigma_yx_contact - s.sigma_xy_contact) AS sigma_minus_contact,
             -0.5 * (s.sigma_xx_kinetic + s.sigma_yy_kinetic) AS pressure_kinetic,
             -0.5 * (s.sigma_xx_contact + s.sigma_yy_contact) AS pressure_contact,
             0.5 * r.gamma_dot + s.omega_mean AS R
      FROM sample_rows AS s
      JOIN runs AS r ON r.run = s.run
    )
  )
);

-- The views of version 12 over the new collision_rows.
CREATE VIEW collisions AS
SELECT collision_id, run, i, j, first_step, first_step + contact_steps - 1 AS last_step,
       cos(pre_phi) AS pre_kx, sin(pre_phi) AS pre_ky, pre_xi_n, pre_xi_t,
       cos(post_phi) AS post_kx, sin(post_phi) AS post_ky, post_xi_n, post_xi_t,
       max_overlap, interference, complete,
       friction_work, normal_work, spring_energy,
       CASE WHEN pre_xi_n > 0 THEN atan(abs(pre_xi_t) / pre_xi_n) END AS theta
FROM (
  SELECT collision_id, run, i, j, first_step, contact_steps, interference, complete,
    b_pre_phi * pi() / 8388608 AS pre_phi, b_post_phi * pi() / 8388608 AS post_phi,
    CASE WHEN ((b_pre_xi_n >> 23) & 255) = 255 THEN NULL
         WHEN ((b_pre_xi_n >> 23) & 255) = 0 THEN (1 - 2 * ((b_pre_xi_n >> 31) & 1)) * (b_pre_xi_n & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * ((b_pre_xi_n >> 31) & 1)) * ((b_pre_xi_n & 8388607) + 8388608) * pow(2.0, ((b_pre_xi_n >> 23) & 255) - 150) END AS pre_xi_n,
    CASE WHEN ((b_pre_xi_t >> 23) & 255) = 255 THEN NULL
         WHEN ((b_pre_xi_t >> 23) & 255) = 0 THEN (1 - 2 * ((b_pre_xi_t >> 31) & 1)) * (b_pre_xi_t & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * ((b_pre_xi_t >> 31) & 1)) * ((b_pre_xi_t & 8388607) + 8388608) * pow(2.0, ((b_pre_xi_t >> 23) & 255) - 150) END AS pre_xi_t,
    CASE WHEN ((b_post_xi_n >> 23) & 255) = 255 THEN NULL
         WHEN ((b_post_xi_n >> 23) & 255) = 0 THEN (1 - 2 * ((b_post_xi_n >> 31) & 1)) * (b_post_xi_n & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * ((b_post_xi_n >> 31) & 1)) * ((b_post_xi_n & 8388607) + 8388608) * pow(2.0, ((b_post_xi_n >> 23) & 255) - 150) END AS post_xi_n,
    CASE WHEN ((b_post_xi_t >> 23) & 255) = 255 THEN NULL
         WHEN ((b_post_xi_t >> 23) & 255) = 0 THEN (1 - 2 * ((b_post_xi_t >> 31) & 1)) * (b_post_xi_t & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * ((b_post_xi_t >> 31) & 1)) * ((b_post_xi_t & 8388607) + 8388608) * pow(2.0, ((b_post_xi_t >> 23) & 255) - 150) END AS post_xi_t,
    CASE WHEN ((b_max_overlap >> 23) & 255) = 255 THEN NULL
         WHEN ((b_max_overlap >> 23) & 255) = 0 THEN (1 - 2 * ((b_max_overlap >> 31) & 1)) * (b_max_overlap & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * ((b_max_overlap >> 31) & 1)) * ((b_max_overlap & 8388607) + 8388608) * pow(2.0, ((b_max_overlap >> 23) & 255) - 150) END AS max_overlap,
    CASE WHEN ((b_friction_work >> 23) & 255) = 255 THEN NULL
         WHEN ((b_friction_work >> 23) & 255) = 0 THEN (1 - 2 * ((b_friction_work >> 31) & 1)) * (b_friction_work & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * ((b_friction_work >> 31) & 1)) * ((b_friction_work & 8388607) + 8388608) * pow(2.0, ((b_friction_work >> 23) & 255) - 150) END AS friction_work,
    CASE WHEN ((b_normal_work >> 23) & 255) = 255 THEN NULL
         WHEN ((b_normal_work >> 23) & 255) = 0 THEN (1 - 2 * ((b_normal_work >> 31) & 1)) * (b_normal_work & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * ((b_normal_work >> 31) & 1)) * ((b_normal_work & 8388607) + 8388608) * pow(2.0, ((b_normal_work >> 23) & 255) - 150) END AS normal_work,
    CASE WHEN ((b_spring_energy >> 23) & 255) = 255 THEN NULL
         WHEN ((b_spring_energy >> 23) & 255) = 0 THEN (1 - 2 * ((b_spring_energy >> 31) & 1)) * (b_spring_energy & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * ((b_spring_energy >> 31) & 1)) * ((b_spring_energy & 8388607) + 8388608) * pow(2.0, ((b_spring_energy >> 23) & 255) - 150) END AS spring_energy

  FROM (
    SELECT c.row_key & 4294967295 AS collision_id, r.run AS run, c.pair / r.N AS i,
           c.pair % r.N AS j, c.first_step,
           CASE WHEN c.steps >= 0 THEN c.steps >> 5 ELSE (-c.steps) >> 16 END AS contact_steps,
           CASE WHEN c.steps >= 0 THEN c.steps & 31 ELSE (-c.steps) & 65535 END AS interference,
           c.post_xi IS NOT NULL AS complete,
           c.angles >> 24 AS b_pre_phi,
           CASE WHEN c.post_xi IS NOT NULL THEN c.angles & 16777215 END AS b_post_phi,
           c.pre_xi >> 32 AS b_pre_xi_n, c.pre_xi & 4294967295 AS b_pre_xi_t,
           c.post_xi >> 32 AS b_post_xi_n, c.post_xi & 4294967295 AS b_post_xi_t,
           c.friction_overlap >> 32 AS b_friction_work, c.friction_overlap & 4294967295 AS b_max_overlap,
           c.spring_normal >> 32 AS b_spring_energy, c.spring_normal & 4294967295 AS b_normal_work
    FROM runs AS r
    JOIN collision_rows AS c
      ON c.row_key BETWEEN (r.run - 1) << 32 AND ((r.run - 1) << 32) + 4294967295
  )
)
UNION ALL
SELECT collision_id, run, i, j, first_step, last_step, pre_kx, pre_ky, pre_xi_n, pre_xi_t,
       post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, complete,
       friction_work, normal_work, spring_energy, theta
FROM collision_rows_double;

-- As in versions 9 to 12.
CREATE VIEW collisions_derived AS
SELECT c.collision_id, c.run, c.i, c.j, c.first_step, c.last_step,
       c.last_step - c.first_step + 1 AS contact_steps,
       c.pre_kx, c.pre_ky, c.pre_xi_n, c.pre_xi_t,
       c.post_kx, c.post_ky, c.post_xi_n, c.post_xi_t,
       c.max_overlap, c.interference, c.complete,
       c.friction_work, c.normal_work, c.spring_energy,
       c.theta,
       CASE WHEN c.pre_xi_n > 0 THEN 0 ELSE 1 END AS theta_undefined,
       CASE WHEN c.complete = 1 AND c.pre_xi_t <> 0 THEN -c.post_xi_t / c.pre_xi_t END AS beta
FROM collisions AS c;
