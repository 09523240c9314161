-- spinshear store, schema version 9: disks of several sizes and the contact laws (docs/schema.md,
-- physics.md §12). Self-contained: it needs only the earlier versions.

-- The laws a run was simulated with, by name (engine/contact_laws.hpp), the spring's κ_t/κ_n
-- (NULL unless tangential_law = 'spring') and the size distribution as its canonical text
-- ('monodisperse', 'bidisperse,ratio=1.4,fraction=0.5', 'uniform,min=0.8,max=1.2',
-- 'lognormal,sigma=0.2', or 'given,disks=N' for the radii of an initial state). Runs stored
-- before these columns were the seed's: Hooke, Coulomb, one size.
ALTER TABLE runs ADD COLUMN normal_law TEXT NOT NULL DEFAULT 'hooke';
ALTER TABLE runs ADD COLUMN tangential_law TEXT NOT NULL DEFAULT 'coulomb';
ALTER TABLE runs ADD COLUMN tangential_stiffness REAL;
ALTER TABLE runs ADD COLUMN size_distribution TEXT NOT NULL DEFAULT 'monodisperse';

-- Each disk of a run: its radius [a] (its mass is radius^2 [m], its moment of inertia
-- radius^4 / 2). Joined to collisions on (run, i) and (run, j). Runs stored before this table
-- have no rows here: their disks all have radius 1.
CREATE TABLE particles (
  run      INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  particle INTEGER NOT NULL,  -- the id, as collisions.i and collisions.j
  radius   REAL NOT NULL,     -- [a]
  PRIMARY KEY (run, particle)
) WITHOUT ROWID;

-- Each collision's own energy books, summed over its steps as the engine sums D and D_n: the
-- work of the tangential force (with a spring, the energy the spring still held at the end is
-- part of it, lost when the contact ended) and of the normal dashpot [m a^2 / t^2], and the
-- spring's energy at the collision's last step (0 without a spring). In both collision tables
-- (0008): float32 bits in collision_rows, REAL in collision_rows_double; the view collisions
-- shows them as REAL. NULL for collisions stored before these columns.
ALTER TABLE collision_rows ADD COLUMN friction_work INTEGER;  -- float32 bits [m a^2/t^2]
ALTER TABLE collision_rows ADD COLUMN normal_work INTEGER;    -- float32 bits [m a^2/t^2]
ALTER TABLE collision_rows ADD COLUMN spring_energy INTEGER;  -- float32 bits [m a^2/t^2]
ALTER TABLE collision_rows_double ADD COLUMN friction_work REAL;
ALTER TABLE collision_rows_double ADD COLUMN normal_work REAL;
ALTER TABLE collision_rows_double ADD COLUMN spring_energy REAL;

-- The views of 0008 again, with the three columns.
DROP VIEW collisions_derived;
DROP VIEW collisions;

CREATE VIEW collisions AS
SELECT collision_id, run, i, j, first_step, last_step,
       cos(pre_phi) AS pre_kx, sin(pre_phi) AS pre_ky, pre_xi_n, pre_xi_t,
       cos(post_phi) AS post_kx, sin(post_phi) AS post_ky, post_xi_n, post_xi_t,
       max_overlap, interference, complete,
       friction_work, normal_work, spring_energy,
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
    CASE WHEN ((friction_work >> 23) & 255) = 0 THEN (1 - 2 * (friction_work < 0)) * (friction_work & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (friction_work < 0)) * ((friction_work & 8388607) + 8388608) * pow(2.0, ((friction_work >> 23) & 255) - 150) END AS friction_work,
    CASE WHEN ((normal_work >> 23) & 255) = 0 THEN (1 - 2 * (normal_work < 0)) * (normal_work & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (normal_work < 0)) * ((normal_work & 8388607) + 8388608) * pow(2.0, ((normal_work >> 23) & 255) - 150) END AS normal_work,
    CASE WHEN ((spring_energy >> 23) & 255) = 0 THEN (1 - 2 * (spring_energy < 0)) * (spring_energy & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (spring_energy < 0)) * ((spring_energy & 8388607) + 8388608) * pow(2.0, ((spring_energy >> 23) & 255) - 150) END AS spring_energy,
    interference, complete
  FROM collision_rows
)
UNION ALL
SELECT collision_id, run, i, j, first_step, last_step, pre_kx, pre_ky, pre_xi_n, pre_xi_t,
       post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, complete,
       friction_work, normal_work, spring_energy, theta
FROM collision_rows_double;

-- As in 0008, with the energy books.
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
