-- spinshear store, schema version 14: whether a run booked each collision's energy work.
--
-- record.collision_books (docs/campaigns.md): 1, the collisions' friction_work and normal_work
-- are the engine's books (physics.md §12); 0, the run left them out, and they are NULL. Runs
-- stored before take 1: their books were kept (runs before version 9 had no such columns, and
-- their works are NULL for that reason).
ALTER TABLE runs ADD COLUMN collision_books INTEGER NOT NULL DEFAULT 1
  CHECK (collision_books IN (0, 1));
