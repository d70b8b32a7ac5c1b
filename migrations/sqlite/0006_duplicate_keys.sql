-- A duplicate upload is the same bytes, read with the same options (test, cam, load,
-- parameters, frame rate, length unit, tracks), by the same owner; no longer the same bytes
-- alone, which handed back a run read another way or stored by someone else.
-- `duplicate_key` is the lower-case hex SHA-256 of the three (see the experiments use
-- case). SQLite cannot compute it, so rows stored before this migration get theirs from
-- the server at start-up, from their `sha256`, `metadata` and run parameters, as the local
-- owner's; until then they are nobody's duplicate.
alter table experiments add column duplicate_key text
    check (duplicate_key is null or length(duplicate_key) = 64);

create index experiments_duplicate_key on experiments (duplicate_key);
