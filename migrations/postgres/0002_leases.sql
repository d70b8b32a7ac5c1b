-- Leases: a running job is held by one worker (`worker_id`) until `lease_until`, which the
-- worker's heartbeat moves forward while it computes. A job whose lease ran out belongs
-- to a worker that died (or lost its database): any process queues it again, or fails it
-- after its last attempt. `not_before` delays the next claim of a job queued again that
-- way (the backoff between attempts). Times are RFC 3339 UTC text like every other.
alter table jobs add column worker_id text;
alter table jobs add column lease_until text;
alter table jobs add column not_before text;
