-- spinshear store, schema version 12: collision rows that fill their pages, about 57 B a row
-- (docs/schema.md, `collisions`). Self-contained: it needs only the earlier versions.
--
-- collision_rows (record.collision_precision = "single", the default) becomes a rowid table keyed
-- row_key = (run - 1) << 32 | collision_id. Its rows are appended in key order, so SQLite fills
-- every page (the WITHOUT ROWID table of version 8 left a tenth of each free and needed a
-- VACUUM to recover it), and the key of run 1, the only run of a run store, costs no more bytes
-- than its collision_id. Pairs of float32 share one 64-bit integer (the high half is the first
-- of the pair, as signed bits; the low half the second, as unsigned bits), and the two normals
-- are angles on a 24-bit grid of 2 pi / 2^24 rad (rounded to nearest: within 1.9e-7 rad, about
-- float32's half-ulp at pi). The view `collisions` shows the same columns as before in physical
-- units; collision_rows_double is unchanged.
--
--   steps          contact_steps * 32 + interference when interference < 32, otherwise
--                  -(contact_steps * 65536 + interference)
--   pre_xi         float32 bits of pre_xi_n (high), pre_xi_t (low)  [a/t]
--   post_xi        float32 bits of post_xi_n, post_xi_t; NULL when the window closed first
--                  (complete = 0)
--   angles         pre_phi_units * 2^24 + post_phi_units: phi = units * pi / 2^23, the first in
--                  [-pi, pi), the second in [0, 2 pi) (0 when incomplete)
--   friction_overlap  float32 bits of friction_work [m a^2/t^2] (high; NaN before version 9)
--                     and max_overlap [a]
--   spring_normal     float32 bits of spring_energy, normal_work [m a^2/t^2]; 0 (no bytes) when
--                     both are 0, as without a spring at e = 1; NULL before version 9
--
-- A half whose exponent bits are all ones (NaN or infinite) is NULL in the view.

DROP VIEW IF EXISTS collisions_derived;
DROP VIEW IF EXISTS collisions;
ALTER TABLE collision_rows RENAME TO collision_rows_v8;

CREATE TABLE collision_rows (
  row_key        INTEGER PRIMARY KEY,  -- (run - 1) << 32 | collision_id
  i              INTEGER NOT NULL,     -- particle indices, i < j
  j              INTEGER NOT NULL,
  first_step     INTEGER NOT NULL,     -- first overlapping step
  steps          INTEGER NOT NULL,     -- contact_steps and interference (above)
  pre_xi         INTEGER NOT NULL,
  post_xi        INTEGER,
  angles         INTEGER NOT NULL,
  friction_overlap INTEGER NOT NULL,
  spring_normal  INTEGER
);

-- The rows of version 8 to 11, in key order; their angles from their float32 angles.
INSERT INTO collision_rows
SELECT ((run - 1) << 32) | collision_id, i, j, first_step,
       CASE WHEN interference < 32 THEN contact_steps * 32 + interference
            ELSE -(contact_steps * 65536 + interference) END,
       (coalesce(pre_xi_n, 2143289344) << 32) | (coalesce(pre_xi_t, 2143289344) & 4294967295),
       CASE WHEN complete = 1
            THEN (coalesce(post_xi_n, 2143289344) << 32) | (coalesce(post_xi_t, 2143289344) & 4294967295) END,
       ((((CAST(round(pre_phi_value * 8388608 / pi()) AS INTEGER) + 8388608) % 16777216 + 16777216)
          % 16777216) - 8388608) * 16777216
         + CASE WHEN complete = 1 THEN
             (CAST(round(post_phi_value * 8388608 / pi()) AS INTEGER) % 16777216 + 16777216) % 16777216
           ELSE 0 END,
       (coalesce(friction_work, 2143289344) << 32) | (coalesce(max_overlap, 2143289344) & 4294967295),
       CASE WHEN spring_energy IS NOT NULL OR normal_work IS NOT NULL
            THEN (coalesce(spring_energy, 2143289344) << 32) | (coalesce(normal_work, 2143289344) & 4294967295) END
FROM (
  SELECT *,
    CASE WHEN ((pre_phi >> 23) & 255) = 0 THEN (1 - 2 * (pre_phi < 0)) * (pre_phi & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (pre_phi < 0)) * ((pre_phi & 8388607) + 8388608) * pow(2.0, ((pre_phi >> 23) & 255) - 150) END AS pre_phi_value,
    CASE WHEN ((post_phi >> 23) & 255) = 0 THEN (1 - 2 * (post_phi < 0)) * (post_phi & 8388607) * pow(2.0, -149)
         ELSE (1 - 2 * (post_phi < 0)) * ((post_phi & 8388607) + 8388608) * pow(2.0, ((post_phi >> 23) & 255) - 150) END AS post_phi_value
  FROM collision_rows_v8
)
ORDER BY run, collision_id;

DROP TABLE collision_rows_v8;

-- The key replaces version 8's foreign key: a run deleted takes its rows with it, as the
-- cascade did.
CREATE TRIGGER collision_rows_of_a_deleted_run AFTER DELETE ON runs
BEGIN
  DELETE FROM collision_rows
  WHERE row_key BETWEEN (old.run - 1) << 32 AND ((old.run - 1) << 32) + 4294967295;
END;

-- The columns and units of version 9's view. A run's rows are found by their key range, through
-- the join on runs: `WHERE run = ...` reads that run's rows and no other's.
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
    SELECT c.row_key & 4294967295 AS collision_id, r.run AS run, c.i, c.j, c.first_step,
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

-- As in version 9.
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
