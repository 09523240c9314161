-- spinshear store, schema version 4: frames of a run's state, to be seen (OVITO) or handed on
-- (LAMMPS) with `spinshear export`.
--
-- A frame is taken every record.snapshots steps (when asked for) and at the end of every
-- complete run (always: the final state of the flow). Each per-particle column is a BLOB of N
-- IEEE-754 doubles in little-endian byte order, particle by particle in the engine's order.

CREATE TABLE snapshots (
  run                 INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE,
  step                INTEGER NOT NULL,
  time                REAL NOT NULL,     -- step dt [t]
  strain              REAL NOT NULL,     -- gamma_dot t
  box                 REAL NOT NULL,     -- L [a]
  lees_edwards_offset REAL NOT NULL,     -- Delta in [0, L) [a]: the image above is shifted by it
  N                   INTEGER NOT NULL,
  final               INTEGER NOT NULL CHECK (final IN (0, 1)),  -- the end of a complete run
  x                   BLOB NOT NULL,     -- [a], in [0, L)
  y                   BLOB NOT NULL,     -- [a], in [0, L)
  vx                  BLOB NOT NULL,     -- [a/t], lab frame (the shear flow included)
  vy                  BLOB NOT NULL,     -- [a/t]
  omega               BLOB NOT NULL,     -- [1/t], about z, counter-clockwise positive
  PRIMARY KEY (run, step)
);
