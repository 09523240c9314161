-- spinshear store, schema version 10: a checkpoint proves that its bytes are intact.
--
-- engine_state_crc32c is the CRC-32C (Castagnoli) of the engine_state blob, computed by the
-- store when it writes the checkpoint (schema/checksum.hpp). A run resumes only from a
-- checkpoint whose blob has that checksum; the engine then checks every field it reads. NULL for
-- a checkpoint written before this column existed (the engine's checks alone apply to it).
ALTER TABLE checkpoints ADD COLUMN engine_state_crc32c INTEGER;
