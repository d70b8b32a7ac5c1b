-- Experiments: what a Tracker upload adds to its run (kind 'experiment'). The run row,
-- its channels (t, z_s and z_u as little-endian f64 blobs in run_channels), its tags and
-- this row are written in one transaction, so an upload is stored whole or not at all.
-- The original bytes are kept exactly as uploaded, so nothing a student sent is lost;
-- their SHA-256 finds a second upload of the same file.
create table experiments (
    run_seq     integer primary key references runs (seq) on delete cascade,
    -- Lower-case hex SHA-256 of `original`.
    sha256      text    not null check (length(sha256) = 64),
    -- File name and media type as the client sent them.
    filename    text    not null,
    media_type  text    not null,
    size_bytes  integer not null check (size_bytes >= 0),
    original    blob    not null,
    -- JSON: the upload's metadata as validated (test, rpm, lobes, load_kg, units, fps, tracks).
    metadata    text    not null,
    -- JSON: how the parser read the file (variant, delimiter, rows dropped, warnings, ...).
    diagnostics text    not null
) strict;

create index experiments_sha256 on experiments (sha256);
