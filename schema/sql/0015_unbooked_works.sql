-- spinshear store, schema version 15: the works of a run without the energy books take no room.
--
-- A run that leaves the collisions' books out (runs.collision_books = 0, the default since
-- record.collision_books became false by default) stores its rows' friction_work and normal_work
-- halves as the bits of 0.0, which take no bytes, instead of a NaN's, which took four (eight in
-- friction_overlap): the view shows them NULL by the run's collision_books, as the C++ readers
-- do. Rows stored before with NaN halves stay NULL by their bits. Only the view changes.
DROP VIEW IF EXISTS collisions_derived;
DROP VIEW IF EXISTS collisions;

-- Version 13's view, the works NULL for a run without the books.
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
           CASE WHEN r.collision_books THEN c.friction_overlap >> 32 END AS b_friction_work, c.friction_overlap & 4294967295 AS b_max_overlap,
           c.spring_normal >> 32 AS b_spring_energy, CASE WHEN r.collision_books THEN c.spring_normal & 4294967295 END AS b_normal_work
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

-- As in versions 9 to 14.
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
