-- A fit's or a sweep's road profile is kept in `profiles` as a run's is: the job's spec
-- holds the profile's stub where its excitation was, and `profile_digest` names the row
-- (a chunk of a sweep reads its sweep's). A profile stays while any run or job refers to
-- it. Jobs queued before this migration, their profile whole in their spec, are moved
-- apart by the server when it starts.
alter table jobs add column profile_digest text references profiles (digest);
create index jobs_profile_digest on jobs (profile_digest) where profile_digest is not null;
