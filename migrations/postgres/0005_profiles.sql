-- Road profiles stored once: a `profile` excitation's samples are kept here as two
-- little-endian f64 blobs (times [s] and heights [m], `points` values each) under the
-- lower-case hex SHA-256 of their bytes, and a run refers to them by `profile_digest`
-- while its `excitation` column keeps only the profile's size and span. Runs sharing a
-- profile share its row; the last run's deletion deletes it. Runs stored before this
-- migration, their profile whole in `excitation` and no digest, are moved apart by the
-- server when it starts.
create table profiles (
    digest text   primary key check (length(digest) = 64),
    points bigint not null check (points >= 2),
    t_s    bytea  not null check (length(t_s) = 8 * points),
    z_r_m  bytea  not null check (length(z_r_m) = 8 * points)
);
alter table runs add column profile_digest text references profiles (digest);
create index runs_profile_digest on runs (profile_digest) where profile_digest is not null;
