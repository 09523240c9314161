-- Schema version 2: the analysis views of the robust roughness estimators and the structure
-- columns of the samples. Self-contained: it needs only 0001.

-- Structure of the dense states (physics.md §6): the hexatic order of the disks per sample,
-- written by the engine as the observables psi6_local, psi6_global and crystalline_fraction.
ALTER TABLE samples ADD COLUMN psi6_local REAL;            -- mean |psi6| of the disks
ALTER TABLE samples ADD COLUMN psi6_global REAL;           -- |mean psi6|: one orientation
ALTER TABLE samples ADD COLUMN crystalline_fraction REAL;  -- disks with |psi6| > 0.7

-- Robust roughness per run and impact-angle bin (physics.md §8): 30 bins of 3 degrees. beta is
-- -post_xi_t / pre_xi_t, with a Cauchy-like tail where xi_t -> 0; beta_regression
-- = -sum(post_xi_t pre_xi_t) / sum(pre_xi_t^2) and the median resist it.
CREATE VIEW collision_roughness_by_angle AS
WITH b AS (
  SELECT run, min(CAST(theta * 30 / 1.5707963267948966 AS INTEGER), 29) AS bin,
         beta, pre_xi_t, post_xi_t
  FROM collisions_derived WHERE theta IS NOT NULL AND beta IS NOT NULL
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
       b.bin * 1.5707963267948966 / 30 AS theta_lower,
       (b.bin + 1) * 1.5707963267948966 / 30 AS theta_upper,
       count(*) AS beta_samples,
       avg(b.beta) AS beta_mean,
       -sum(b.post_xi_t * b.pre_xi_t) / sum(b.pre_xi_t * b.pre_xi_t) AS beta_regression,
       m.beta_median
FROM b JOIN medians AS m ON m.run = b.run AND m.bin = b.bin
GROUP BY b.run, b.bin;

-- Per run: the plain mean of beta, the xi_t^2-weighted mean (the average that enters Lun's eta2)
-- and the median over every collision with beta.
CREATE VIEW collision_roughness_by_run AS
WITH b AS (
  SELECT run, beta, pre_xi_t, post_xi_t FROM collisions_derived WHERE beta IS NOT NULL
), ranked AS (
  SELECT run, beta, row_number() OVER (PARTITION BY run ORDER BY beta) AS k,
         count(*) OVER (PARTITION BY run) AS n
  FROM b
), medians AS (
  SELECT run, avg(beta) AS beta_median FROM ranked
  WHERE k IN ((n + 1) / 2, (n + 2) / 2) GROUP BY run
)
SELECT b.run, count(*) AS beta_samples, avg(b.beta) AS beta_mean,
       -sum(b.post_xi_t * b.pre_xi_t) / sum(b.pre_xi_t * b.pre_xi_t) AS beta_weighted,
       m.beta_median
FROM b JOIN medians AS m ON m.run = b.run
GROUP BY b.run;

-- Per run: the structure observables against nu (block averages from summaries).
CREATE VIEW structure_by_run AS
SELECT r.run, r.run_id, r.nu, r.nu_requested, r.mu, r.gamma_dot, r.tau_scaled,
       max(CASE WHEN s.observable = 'Z' THEN s.mean END) AS Z,
       max(CASE WHEN s.observable = 'Z' THEN s.stderr END) AS Z_err,
       max(CASE WHEN s.observable = 'psi6_local' THEN s.mean END) AS psi6_local,
       max(CASE WHEN s.observable = 'psi6_local' THEN s.stderr END) AS psi6_local_err,
       max(CASE WHEN s.observable = 'psi6_global' THEN s.mean END) AS psi6_global,
       max(CASE WHEN s.observable = 'psi6_global' THEN s.stderr END) AS psi6_global_err,
       max(CASE WHEN s.observable = 'crystalline_fraction' THEN s.mean END) AS crystalline_fraction,
       max(CASE WHEN s.observable = 'crystalline_fraction' THEN s.stderr END)
         AS crystalline_fraction_err
FROM runs AS r LEFT JOIN summaries AS s ON s.run = r.run
GROUP BY r.run;
