-- Jobs of three kinds: a `simulation` computes its run (one job per run, as before); a
-- `fit` (parameter identification) or a `sweep` (parameter study) has no run of its own
-- and keeps its JSON `result` on the job row. SQLite cannot relax `run_seq not null` in
-- place, so the table is rebuilt with the same rows; nothing references `jobs`.
create table jobs_new (
    seq              integer primary key,
    id               text    not null unique,
    kind             text    not null default 'simulation' check (kind in ('simulation', 'fit', 'sweep')),
    run_seq          integer unique references runs (seq) on delete cascade,
    status           text    not null check (status in ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    progress         real    not null default 0 check (progress >= 0 and progress <= 1),
    attempts         integer not null default 0,
    cancel_requested integer not null default 0,
    error            text,
    -- The validated request the worker runs, as JSON.
    spec             text    not null,
    -- The outcome of a fit or sweep, as JSON (simulations store theirs on the run).
    result           text,
    created_at       text    not null,
    started_at       text,
    finished_at      text,
    check ((kind = 'simulation') = (run_seq is not null))
) strict;

insert into jobs_new (seq, id, kind, run_seq, status, progress, attempts, cancel_requested,
                      error, spec, created_at, started_at, finished_at)
select seq, id, 'simulation', run_seq, status, progress, attempts, cancel_requested,
       error, spec, created_at, started_at, finished_at
from jobs;

drop table jobs;
alter table jobs_new rename to jobs;
create index jobs_status_seq on jobs (status, seq);
create index jobs_kind_seq on jobs (kind, seq);
