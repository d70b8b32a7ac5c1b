-- Retried submissions: a job submitted with an `Idempotency-Key` keeps the SHA-256 (hex)
-- of its caller and key, unique among jobs, and the fingerprint of its request, so a
-- retry of the same request answers the job it queued instead of queuing another, and a
-- key reused for another request is refused.
alter table jobs add column idempotency_key text;
alter table jobs add column request_digest text;
create unique index jobs_idempotency_key on jobs (idempotency_key) where idempotency_key is not null;
