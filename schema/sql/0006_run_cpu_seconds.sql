-- spinshear store, schema version 6: the CPU time a run cost, beside its wall clock.
--
-- cpu_seconds is the processor time (user + system, every thread of the run's process, from
-- getrusage RUSAGE_SELF) of the committed work of all sessions: unlike wall_seconds it does not
-- grow when other work shares the machine, so it is what `spinshear report cost` compares.
-- NULL for runs written before this column existed.
ALTER TABLE runs ADD COLUMN cpu_seconds REAL;
