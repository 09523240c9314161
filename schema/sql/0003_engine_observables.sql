-- New engine observables (docs/engine.md): one samples column each, in the order of
-- engine::Observable. Summaries need nothing: they are rows keyed by the observable's name.
ALTER TABLE samples ADD COLUMN dissipation_normal REAL;  -- [m/t^3] power of the normal dashpot per area
ALTER TABLE samples ADD COLUMN dissipation_halfstep REAL;  -- [m/t^3] half-step estimate (1/A) sum |f| |xi_t|

-- The normal restitution coefficient of the run (physics.md §2); 1 for every earlier run.
ALTER TABLE runs ADD COLUMN restitution REAL NOT NULL DEFAULT 1.0;
