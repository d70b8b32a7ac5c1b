-- Jobs: the durable work queue. A job is committed before its POST is answered, claimed
-- by one worker at a time, and re-queued on start if the process died while running it.
-- `unique (run_seq)` makes a run's results exactly-once: one job per run.
create table jobs (
    seq              integer primary key,
    id               text    not null unique,
    run_seq          integer not null unique references runs (seq) on delete cascade,
    status           text    not null check (status in ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    progress         real    not null default 0 check (progress >= 0 and progress <= 1),
    attempts         integer not null default 0,
    cancel_requested integer not null default 0,
    error            text,
    -- The validated request the worker runs, as JSON.
    spec             text    not null,
    created_at       text    not null,
    started_at       text,
    finished_at      text
) strict;

create index jobs_status_seq on jobs (status, seq);
