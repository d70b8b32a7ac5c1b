-- Runs: one row per simulated or experimental run. `seq` orders runs (newest first in
-- listings, and the pagination cursor); `id` is the opaque public identifier.
create table runs (
    seq            integer primary key,
    id             text    not null unique,
    kind           text    not null check (kind in ('simulation', 'experiment')),
    name           text    not null,
    status         text    not null check (status in ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    error          text,
    created_at     text    not null,
    finished_at    text,
    -- JSON documents, as validated: parameters, excitation, initial state, analysis.
    params         text,
    excitation     text,
    initial        text,
    duration_s     real,
    sample_rate_hz real,
    n_samples      integer,
    offset_m       real,
    notes          text,
    analysis       text
) strict;

create index runs_kind_seq on runs (kind, seq);

-- Tags as key/value rows so that `tag=KEY:VALUE` filters use an index.
create table run_tags (
    run_seq integer not null references runs (seq) on delete cascade,
    key     text    not null,
    value   text    not null,
    primary key (run_seq, key)
) strict;

create index run_tags_key_value on run_tags (key, value);

-- Samples: one row per channel holding a little-endian f64 array (8 bytes a value).
-- Simulations store z_r, z_u, v_u, z_s, v_s; t and derived channels are computed on read.
create table run_channels (
    run_seq integer not null references runs (seq) on delete cascade,
    name    text    not null,
    data    blob    not null,
    primary key (run_seq, name)
) strict;
