-- spinshear store, schema version 8: disks of several sizes and the contact laws (docs/schema.md,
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
-- spring's energy at the collision's last step (0 without a spring). NULL for collisions stored
-- before these columns.
ALTER TABLE collisions ADD COLUMN friction_work REAL;
ALTER TABLE collisions ADD COLUMN normal_work REAL;
ALTER TABLE collisions ADD COLUMN spring_energy REAL;
