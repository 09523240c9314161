-- Schema version 7: the contact value g0 with its window tied to the contact peak, the
-- fixed-window fit g0_fit beside it, a drift test of every summary's window, and warm-ups that
-- the drift test chooses (physics.md §6 and §13; docs/schema.md). Self-contained: it needs
-- only 0001.

-- The drift test of the window (engine::DriftTest): the mean of the window's last third minus
-- that of its first third, in the observable's unit, its standard error, their ratio, and the
-- verdict |drift_z| <= 3. All NULL for runs stored before, and stationary NULL for a window
-- too short to be tested (fewer than 12 blocks).
ALTER TABLE summaries ADD COLUMN drift REAL;
ALTER TABLE summaries ADD COLUMN drift_stderr REAL;
ALTER TABLE summaries ADD COLUMN drift_z REAL;
ALTER TABLE summaries ADD COLUMN stationary INTEGER CHECK (stationary IN (0, 1));

-- The window of the contact value's fit and the half width of the contact peak it follows
-- [a]; g0_peak_width NULL when g(r) has no peak within 0.4a of contact (a dilute gas). NULL for
-- runs stored before (their g0 row is the fixed-window fit, today's g0_fit).
ALTER TABLE run_results ADD COLUMN g0_window REAL;
ALTER TABLE run_results ADD COLUMN g0_peak_width REAL;

-- A warm-up of warmup_strain = 'auto' (runs.warmup_steps is then the warm-up the run took, and
-- max_warmup_steps its cap); warmup_auto = 0 for a warm-up given as a number, NULL for runs
-- stored before.
ALTER TABLE runs ADD COLUMN warmup_auto INTEGER CHECK (warmup_auto IN (0, 1));
ALTER TABLE runs ADD COLUMN max_warmup_steps INTEGER;

-- The pair counts behind g0 (engine/contact_value.hpp): for every rung k of the ladder of
-- windows w_k = 0.4a / 2^k (k = 0 .. 11), 16 bins of width w_k / 16 from contact on, summed
-- over the run's gr_samples evaluations. A pair at distance x from contact is in every rung
-- with w_k > x.
CREATE TABLE contact_distribution (
  run     INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  rung    INTEGER NOT NULL,
  bin     INTEGER NOT NULL,
  r_lower REAL NOT NULL,     -- [a]
  r_upper REAL NOT NULL,     -- [a]
  count   INTEGER NOT NULL,  -- pairs in [r_lower, r_upper), summed over gr_samples evaluations
  PRIMARY KEY (run, rung, bin)
) WITHOUT ROWID;

-- Per run: whether the window of sigma_plus, pressure and T_t is stationary (the three the
-- 'auto' warm-up tests), and the verdict of all three together (NULL when one is untested).
CREATE VIEW run_stationarity AS
SELECT r.run, r.run_id,
       max(CASE s.observable WHEN 'sigma_plus' THEN s.stationary END) AS sigma_plus_stationary,
       max(CASE s.observable WHEN 'sigma_plus' THEN s.drift_z END) AS sigma_plus_drift_z,
       max(CASE s.observable WHEN 'pressure' THEN s.stationary END) AS pressure_stationary,
       max(CASE s.observable WHEN 'pressure' THEN s.drift_z END) AS pressure_drift_z,
       max(CASE s.observable WHEN 'T_t' THEN s.stationary END) AS T_t_stationary,
       max(CASE s.observable WHEN 'T_t' THEN s.drift_z END) AS T_t_drift_z,
       CASE WHEN count(s.stationary) = 3 THEN min(s.stationary) END AS stationary
FROM runs AS r
LEFT JOIN summaries AS s
  ON s.run = r.run AND s.observable IN ('sigma_plus', 'pressure', 'T_t')
GROUP BY r.run;
