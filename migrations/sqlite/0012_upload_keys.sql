-- Retried uploads: an upload sent with an `Idempotency-Key` keeps, on the experiment it
-- stored, the SHA-256 (hex) of its caller and key, unique among experiments, and the
-- fingerprint of its request (the file's bytes, name and media type and what the
-- uploader said of it), so that a repetition is answered with that run instead of storing
-- another, even when a copy was asked for, and a key reused for another upload is refused.
alter table experiments add column idempotency_key text;
alter table experiments add column request_digest text;
create unique index experiments_idempotency_key on experiments (idempotency_key)
    where idempotency_key is not null;
