-- Chunked sweeps: a large sweep is its job (the parent, which no worker claims) and chunk
-- rows, each a job of its own (claimed, leased, retried and fenced like any other) that
-- computes a range of the grid's points and keeps that part of the table as its
-- `result`. `parent_seq` links a chunk to its sweep; `chunk` is its place in point order
-- (null for the row that assembles the parts, queued when the last part is stored). On
-- the parent, `chunks` is the number of parts and `chunks_done` how many are stored.
alter table jobs add column parent_seq bigint references jobs (seq) on delete cascade;
alter table jobs add column chunk bigint;
alter table jobs add column chunks bigint;
alter table jobs add column chunks_done bigint not null default 0;
create index jobs_parent_seq on jobs (parent_seq, chunk);
