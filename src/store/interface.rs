//! The store's interface: every operation the use cases and the job runner call, the same
//! on both backends. [`Store`] forwards each to the backend it opened; the backends'
//! methods are the queries of `sql/` compiled once per engine (see the module docs of
//! [`crate::store`]), so what is documented here is what both do.

use super::{
    AuditEntry, CancelOutcome, ClaimedJob, Course, CourseId, Engine, JobId, JobKind, JobStatus,
    KeyedJob, Memberships, NewAudit, NewCourse, NewExperiment, NewJob, NewMember, NewToken,
    NextClaim, Original, Person, PersonId, RosterEntry, RunFilter, RunId, SessionInfo, Store,
    StoreError, Stored, StoredJob, StoredRun, StudyFilter, StudyRun, SubmissionKey, Team, TeamId,
    TokenCheck, TokenGrant, TokenId, TokenInfo, UnkeyedExperiment,
};
use crate::access::Role;
use crate::model::channels::Channel;
use crate::model::excitation::Profile;
use crate::model::grid::TimeWindow;
use crate::model::series::{MeasuredSeries, RunSeries};
use crate::model::spec::Simulation;
use serde_json::Value;
use std::time::Duration;

/// `impl Store` with each method given, forwarding to the backend's method of that name.
macro_rules! interface {
    ($(
        $(#[$doc:meta])*
        pub async fn $name:ident(&self $(, $arg:ident: $ty:ty)*) $(-> $ret:ty)?;
    )*) => {
        impl Store {
            $(
                $(#[$doc])*
                pub async fn $name(&self $(, $arg: $ty)*) $(-> $ret)? {
                    match &self.engine {
                        Engine::Sqlite(b) => b.$name($($arg),*).await,
                        Engine::Postgres(b) => b.$name($($arg),*).await,
                    }
                }
            )*
        }
    };
}

interface! {
    // the database
    /// Closes the connections, waiting for them to return. SQLite folds the write-ahead
    /// log into the main file (then empty), so that the file alone is the whole database.
    pub async fn close(&self);

    /// Checks that the database answers a trivial query.
    ///
    /// # Errors
    /// When it does not.
    pub async fn ping(&self) -> Result<(), StoreError>;

    /// Checks that the database takes a write again after writes were refused for a full
    /// disk. SQLite: rewrites the header's user version with its own value, a committed
    /// one-page write. PostgreSQL refuses each write on a full disk by itself, and a probe
    /// write there could fill its log (which stops the server): it only checks that the
    /// server answers.
    ///
    /// # Errors
    /// [`StoreError::Full`] while the disk is still full; database errors.
    pub async fn probe_write(&self) -> Result<(), StoreError>;

    /// `text` (RFC 3339, any offset) as the store writes times: UTC with milliseconds
    /// (`2025-06-30T21:59:59.000Z`), so stored times compare as text.
    ///
    /// # Errors
    /// [`StoreError::Invalid`] when `text` is no RFC 3339 time.
    pub async fn normalize_time(&self, text: &str) -> Result<String, StoreError>;

    /// Size of the database in bytes (SQLite: its file; PostgreSQL: the database).
    ///
    /// # Errors
    /// Database errors.
    pub async fn file_size_bytes(&self) -> Result<i64, StoreError>;

    /// Gives free space back (SQLite: rebuilds the file and folds the log into it;
    /// PostgreSQL: `VACUUM`).
    ///
    /// # Errors
    /// Database errors.
    pub async fn vacuum(&self) -> Result<(), StoreError>;

    // courses
    /// Whether any account exists: the server leaves personal mode once one does.
    ///
    /// # Errors
    /// Database errors.
    pub async fn has_accounts(&self) -> Result<bool, StoreError>;
    /// Creates a course.
    ///
    /// # Errors
    /// [`StoreError::Conflict`] when the code exists; [`StoreError::Invalid`] when the
    /// term's end is no RFC 3339 time.
    pub async fn create_course(&self, course: &NewCourse<'_>) -> Result<Course, StoreError>;
    /// The course of that code.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn course_by_code(&self, code: &str) -> Result<Course, StoreError>;
    /// The course of that id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_course(&self, id: &CourseId) -> Result<Course, StoreError>;
    /// Creates a team of a course.
    ///
    /// # Errors
    /// [`StoreError::Conflict`] when the course has a team of that name;
    /// [`StoreError::NotFound`] when there is no such course.
    pub async fn create_team(&self, course: &CourseId, name: &str) -> Result<Team, StoreError>;
    /// The team of that id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_team(&self, id: &TeamId) -> Result<Team, StoreError>;
    /// The course's team of that name.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn team_by_name(&self, course: &CourseId, name: &str) -> Result<Team, StoreError>;
    /// The course's teams by name.
    ///
    /// # Errors
    /// Database errors.
    pub async fn list_teams(&self, course: &CourseId) -> Result<Vec<Team>, StoreError>;
    /// Renames a team.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such team; [`StoreError::Conflict`]
    /// when its course has a team of the new name.
    pub async fn rename_team(&self, team: &TeamId, name: &str) -> Result<(), StoreError>;
    /// Sets when the course's results are released (`None`: never) and whether team
    /// names show after release; returns the course as changed.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] for no such course; [`StoreError::Invalid`] for a time
    /// that is not RFC 3339.
    pub async fn set_release( &self, course: &CourseId, release_at: Option<&str>, show_team_names: bool) -> Result<Course, StoreError>;
    /// Hands every run and job that belongs to no course to `team` of `course`, written
    /// by `author`: how a year of personal-mode data joins a class. Returns how many runs
    /// and jobs moved.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the team is not one of the course's, or there is no
    /// such author.
    pub async fn assign_runs( &self, course: &CourseId, team: &TeamId, author: &crate::store::PersonId) -> Result<(u64, u64), StoreError>;

    // people
    /// Creates a person (no password, no enrollment).
    ///
    /// # Errors
    /// [`StoreError::Conflict`] when the username exists, in any letter case.
    pub async fn create_person( &self, username: &str, display_name: &str) -> Result<Person, StoreError>;
    /// The person of that id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_person(&self, id: &PersonId) -> Result<Person, StoreError>;
    /// The person of that username, compared case-insensitively.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn person_by_username(&self, username: &str) -> Result<Person, StoreError>;
    /// A person and their password hash (a PHC string, `None` before one is set), for a
    /// login to verify.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when no person has that username.
    pub async fn login_credentials( &self, username: &str) -> Result<(Person, Option<String>), StoreError>;
    /// Makes a person a site administrator (or not).
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such person.
    pub async fn set_site_admin(&self, person: &PersonId, admin: bool) -> Result<(), StoreError>;
    /// Enrolls a person in a course with a role, and for a student a team of that course.
    ///
    /// # Errors
    /// [`StoreError::Conflict`] when already enrolled; [`StoreError::NotFound`] when the
    /// person, course or team (of that course) does not exist; [`StoreError::Invalid`]
    /// for a staff member with a team.
    pub async fn enroll( &self, person: &PersonId, course: &CourseId, role: Role, team: Option<&TeamId>) -> Result<(), StoreError>;
    /// Ends a person's enrollment in a course, and their page sessions (their next
    /// request signs in anew, with what they still hold).
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when they were not enrolled.
    pub async fn unenroll(&self, person: &PersonId, course: &CourseId) -> Result<(), StoreError>;
    /// Changes a person's role (and team) in a course, and ends their page sessions.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when they are not enrolled or the team is not one of the
    /// course's; [`StoreError::Invalid`] for a staff member with a team.
    pub async fn change_role( &self, person: &PersonId, course: &CourseId, role: Role, team: Option<&TeamId>) -> Result<(), StoreError>;
    /// Enrolls every member in one transaction: all are stored, or none. People are
    /// created when their username is new; teams when the course has none of the name;
    /// a set-password link is stored for each person who has no password. Returns each
    /// member's person and whether their link was stored, in order.
    ///
    /// # Errors
    /// [`StoreError::Conflict`] naming the username already enrolled in the course;
    /// [`StoreError::Invalid`] for a staff member with a team; [`StoreError::NotFound`]
    /// when there is no such course.
    pub async fn add_members( &self, course: &CourseId, members: &[NewMember<'_>]) -> Result<Vec<(Person, bool)>, StoreError>;
    /// A course's roster: staff first, then students by team, each by username.
    ///
    /// # Errors
    /// Database errors.
    pub async fn roster(&self, course: &CourseId) -> Result<Vec<RosterEntry>, StoreError>;
    /// Every course a person is enrolled in, with role and team, and whether they are a
    /// site administrator.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such person.
    pub async fn membership_of(&self, person: &PersonId) -> Result<Memberships, StoreError>;

    // tokens
    /// Stores a token. Its expiry is `expires_at`, else the course's end of term.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the person, team or course does not exist;
    /// [`StoreError::Invalid`] for an expiry that is no RFC 3339 time;
    /// [`StoreError::Conflict`] when the lookup is taken (generate another token).
    pub async fn create_token(&self, token: &NewToken<'_>) -> Result<TokenInfo, StoreError>;
    /// One token as listed.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_token(&self, id: &TokenId) -> Result<TokenInfo, StoreError>;
    /// The token of that lookup, if its hash matches (compared in constant time) and it
    /// is neither revoked nor expired.
    ///
    /// # Errors
    /// Database errors, or a damaged row.
    pub async fn authenticate_token( &self, lookup: &str, hash: &str) -> Result<TokenCheck, StoreError>;
    /// Records that a granted token was used: writes `last_used_at` only when the last
    /// write is over a minute old. Returns whether it wrote.
    ///
    /// # Errors
    /// Database errors.
    pub async fn touch_token(&self, grant: &TokenGrant) -> Result<bool, StoreError>;
    /// Tokens, newest first: every token, or those of one course.
    ///
    /// # Errors
    /// Database errors, or a damaged row.
    pub async fn list_tokens( &self, course: Option<&CourseId>) -> Result<Vec<TokenInfo>, StoreError>;
    /// A person's own tokens, newest first.
    ///
    /// # Errors
    /// Database errors, or a damaged row.
    pub async fn tokens_of(&self, person: &PersonId) -> Result<Vec<TokenInfo>, StoreError>;
    /// Revokes a token (again is harmless: the first revocation's time stays).
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such token.
    pub async fn revoke_token(&self, id: &TokenId) -> Result<TokenInfo, StoreError>;

    // sessions
    /// Stores a session of `person` that ends `lifetime` from now whatever its use.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such person.
    pub async fn create_session( &self, hash: &str, person: &PersonId, lifetime: Duration) -> Result<(), StoreError>;
    /// The session of that hash, unless it passed its absolute expiry or was unused for
    /// `idle`. Marks it seen (at most once a minute, so most requests write nothing).
    ///
    /// # Errors
    /// Database errors.
    pub async fn session( &self, hash: &str, idle: Duration) -> Result<Option<SessionInfo>, StoreError>;
    /// Ends one session (a logout).
    ///
    /// # Errors
    /// Database errors.
    pub async fn delete_session(&self, hash: &str) -> Result<(), StoreError>;
    /// Ends every session of a person; returns how many there were.
    ///
    /// # Errors
    /// Database errors.
    pub async fn delete_sessions_of(&self, person: &PersonId) -> Result<u64, StoreError>;
    /// Deletes sessions past their absolute expiry or idle for `idle`; returns how many.
    ///
    /// # Errors
    /// Database errors.
    pub async fn purge_sessions(&self, idle: Duration) -> Result<u64, StoreError>;

    // password_links
    /// Stores a set-password link for `person`, valid for `lifetime`; the person's
    /// earlier unused links stop working.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such person.
    pub async fn create_password_link( &self, hash: &str, person: &PersonId, lifetime: Duration) -> Result<(), StoreError>;
    /// The person an unused, unexpired link is for (to show whose password is set).
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the link is unknown, used or expired.
    pub async fn password_link(&self, hash: &str) -> Result<Person, StoreError>;
    /// Spends a link: sets the person's password hash (a PHC string), marks the link used
    /// and ends the person's sessions. Returns the person.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the link is unknown, used or expired.
    pub async fn consume_password_link( &self, hash: &str, password_hash: &str) -> Result<PersonId, StoreError>;

    // audit
    /// Appends an audit row.
    ///
    /// # Errors
    /// Database errors.
    pub async fn append_audit(&self, entry: &NewAudit<'_>) -> Result<(), StoreError>;
    /// A course's audit rows, newest first: at most `limit`, older than `before_seq`.
    ///
    /// # Errors
    /// Database errors.
    pub async fn course_audit( &self, course: &CourseId, before_seq: Option<i64>, limit: i64) -> Result<Vec<AuditEntry>, StoreError>;

    // runs
    /// Inserts the run of `sim` and its queued job in one transaction, unless the job's
    /// capacity of jobs are already waiting. Returns the run's id.
    ///
    /// # Errors
    /// [`StoreError::QueueFull`] at capacity; [`StoreError::Conflict`] when a job with
    /// the same key exists; database errors.
    pub async fn insert_simulation( &self, job: &NewJob<'_>, sim: &Simulation) -> Result<RunId, StoreError>;
    /// One run by its public id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_run(&self, id: &RunId) -> Result<StoredRun, StoreError>;
    /// Runs matching `filter`, newest first.
    ///
    /// # Errors
    /// Database errors.
    pub async fn list_runs(&self, filter: &RunFilter) -> Result<Vec<StoredRun>, StoreError>;
    /// Deletes a run with its samples, tags and job (and its road profile, when no other
    /// run uses it).
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn delete_run(&self, id: &RunId) -> Result<(), StoreError>;
    /// Moves the road profiles of runs stored before profiles were kept apart into
    /// `profiles`, one run a transaction; returns how many runs it moved.
    ///
    /// # Errors
    /// Database errors; [`StoreError::Corrupt`] for a stored excitation that is not one.
    pub async fn move_earlier_profiles(&self) -> Result<usize, StoreError>;
    /// The fits and sweeps whose spec holds a road profile whole (queued before their
    /// profiles were kept apart), oldest first.
    ///
    /// # Errors
    /// Database errors.
    pub async fn jobs_with_whole_profiles(&self) -> Result<Vec<JobId>, StoreError>;
    /// The spec of job `id` as stored; `None` when there is no such job.
    ///
    /// # Errors
    /// Database errors.
    pub async fn job_spec(&self, id: &JobId) -> Result<Option<String>, StoreError>;
    /// Keeps the road profile of job `id` apart, as a new fit's or sweep's is: stores
    /// `profile` in `profiles` and `spec` (with the profile's stub in its place) with the
    /// reference to it, unless the job has one already.
    ///
    /// # Errors
    /// Database errors.
    pub async fn keep_job_profile_apart(&self, id: &JobId, spec: &str, profile: &Profile) -> Result<(), StoreError>;

    // series
    /// Loads from storage what reading `channels` of `run` needs, as the run's kind of
    /// series. The run's row and its channels are read in one read transaction, so they
    /// come from one snapshot of the database: a run deleted meanwhile is not found, never
    /// read in part. Regenerating a road (an ISO profile over many samples) is CPU work,
    /// so it runs on a blocking thread. With a `window`, a simulation is read as the part
    /// of it within that time (its rows found on its grid, only their bytes read; its road
    /// still regenerated whole); an experiment is read whole.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the run was deleted meanwhile (or is no longer
    /// finished); [`StoreError::Corrupt`] when a finished run lacks a channel or its
    /// channels disagree with it on the number of samples; database errors.
    pub async fn load_series( &self, run: &StoredRun, channels: &[Channel], window: Option<TimeWindow>) -> Result<RunSeries, StoreError>;
    /// The measured track of an experiment: `t`, `z_s` and, when stored, `z_u`.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] for a run that is not an experiment; database errors.
    pub async fn load_track(&self, run: &StoredRun) -> Result<MeasuredSeries, StoreError>;

    // experiments
    /// The newest experiment with this duplicate key.
    ///
    /// # Errors
    /// Database errors.
    pub async fn find_duplicate(&self, duplicate_key: &str) -> Result<Option<RunId>, StoreError>;
    /// The experiments that have no duplicate key yet (stored before keys existed).
    ///
    /// # Errors
    /// Database errors; [`StoreError::Corrupt`] for a stored document that is not JSON.
    pub async fn unkeyed_experiments(&self) -> Result<Vec<UnkeyedExperiment>, StoreError>;
    /// Gives the experiment of run `run_seq` its duplicate key, if it has none yet.
    ///
    /// # Errors
    /// Database errors.
    pub async fn set_duplicate_key(&self, run_seq: i64, key: &str) -> Result<(), StoreError>;
    /// Stores an experiment in one transaction, unless `allow_duplicate` is false and an
    /// experiment with the same duplicate key is already stored (checked inside the
    /// transaction, so two identical uploads at once still give one run).
    ///
    /// # Errors
    /// Database errors; nothing is stored then.
    pub async fn insert_experiment( &self, new: &NewExperiment, allow_duplicate: bool) -> Result<Stored, StoreError>;
    /// The run an upload under `key` stored before, when it came with the same request;
    /// `None` when the key stored nothing. (A repetition is answered from this before its
    /// file is read again; [`Store::insert_experiment`] still settles two that race.)
    ///
    /// # Errors
    /// [`StoreError::KeyReused`] when the key came with another request; database errors.
    pub async fn experiment_by_key(&self, key: &SubmissionKey) -> Result<Option<RunId>, StoreError>;
    /// The original upload of an experiment.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the run does not exist or is not an experiment.
    pub async fn get_original(&self, run_id: &RunId) -> Result<Original, StoreError>;

    // jobs
    /// Claims the oldest queued job that is due (a job queued again after its worker died
    /// waits out its backoff) for `worker_id`, leased for `lease`, marking it and its run
    /// `running` and counting the attempt. On PostgreSQL, claims running at once skip each
    /// other's rows (`FOR UPDATE SKIP LOCKED`).
    ///
    /// # Errors
    /// Database errors.
    pub async fn claim_next_job(&self, worker_id: &str, lease: Duration) -> Result<Option<ClaimedJob>, StoreError>;
    /// Records progress (0–1) of a running job and renews its lease for `lease` (the
    /// heartbeat); returns whether it should stop: a cancel was requested, or the job is
    /// no longer this worker's in this attempt.
    ///
    /// # Errors
    /// Database errors.
    pub async fn set_progress(&self, job: &ClaimedJob, progress: f64, lease: Duration) -> Result<bool, StoreError>;
    /// Stores the results of a running simulation and marks it `succeeded`, storing
    /// nothing when the job is no longer running (cancelled, deleted or requeued); with
    /// `next`, claims that worker's next job in the same transaction (as
    /// [`Store::claim_next_job`] would: one write instead of two) and returns it.
    ///
    /// # Errors
    /// Database errors; nothing is stored or claimed then.
    pub async fn complete_simulation( &self, job: &ClaimedJob, channels: &[(&str, &[f64])], analysis: &Value, n_samples: usize, next: Option<NextClaim<'_>>) -> Result<Option<ClaimedJob>, StoreError>;
    /// Queues a fit or sweep (`kind`), unless the job's capacity of jobs are already
    /// waiting.
    ///
    /// # Errors
    /// [`StoreError::QueueFull`] at capacity; [`StoreError::Conflict`] when a job with
    /// the same key exists; database errors.
    pub async fn insert_study( &self, job: &NewJob<'_>, kind: JobKind) -> Result<(), StoreError>;
    /// The job queued with the submission key `key` (a [`crate::store::SubmissionKey`]'s),
    /// if any, read where writes go (so a job just committed is found).
    ///
    /// # Errors
    /// Database errors.
    pub async fn job_by_key(&self, key: &str) -> Result<Option<KeyedJob>, StoreError>;
    /// Stores a study's result and the runs it produced, and marks it `succeeded`,
    /// all in one transaction; a chunked sweep's assembly stores them on its sweep.
    /// Returns `false` (storing nothing) when the job is no longer running in this
    /// attempt, or its sweep has ended.
    ///
    /// # Errors
    /// Database errors.
    pub async fn complete_study( &self, job: &ClaimedJob, result_json: &str, runs: &[StudyRun<'_>]) -> Result<bool, StoreError>;
    /// Queues a sweep as chunks (see [`crate::store::jobs`]): the sweep `job`, which no
    /// worker claims, and one child job per spec of `chunks`, in point order, unless the
    /// job's capacity of jobs are already waiting (the sweep counts as one).
    ///
    /// # Errors
    /// [`StoreError::QueueFull`] at capacity; [`StoreError::Conflict`] when a job with
    /// the same key exists; database errors.
    pub async fn insert_chunked_sweep( &self, job: &NewJob<'_>, chunks: &[String]) -> Result<(), StoreError>;
    /// Stores a running chunk's part of its sweep's table and counts it on the sweep; the
    /// last part queues the sweep's assembly (spec `assembly_spec`), exactly once. Returns
    /// `false` when the chunk is no longer running in this attempt (nothing stored), or
    /// its sweep has ended (the chunk is cancelled).
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] for a job that is no chunk; database errors.
    pub async fn complete_chunk( &self, job: &ClaimedJob, part_json: &str, assembly_spec: &str) -> Result<bool, StoreError>;
    /// The parts of the sweep of `job` (its assembly), as the chunks stored them, in
    /// point order.
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] when a part is missing; database errors.
    pub async fn sweep_parts(&self, job: &ClaimedJob) -> Result<Vec<String>, StoreError>;
    /// The road profile the spec of `job` refers to by its stub (a chunk's or assembly's:
    /// its sweep's), read whole; `None` for a job without one.
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] when its samples are missing or damaged; database errors.
    pub async fn job_profile(&self, job: &ClaimedJob) -> Result<Option<Profile>, StoreError>;
    /// Ends a running job with `status` (failed or cancelled) and a reason; a chunk's
    /// ends its sweep with the same status and reason.
    ///
    /// # Errors
    /// Database errors.
    pub async fn finish_job_unsuccessfully( &self, job: &ClaimedJob, status: JobStatus, reason: &str) -> Result<(), StoreError>;
    /// Puts a job this process claimed back in the queue, with its run: the server is
    /// stopping and the job stopped cooperatively (or had not started). The attempt is
    /// given back: `max_attempts` counts the attempts that died with their process (a
    /// job that may be what kills it), and this one did not. Returns `false` when the job
    /// was no longer running in this attempt.
    ///
    /// # Errors
    /// Database errors.
    pub async fn requeue_job(&self, job: &ClaimedJob) -> Result<bool, StoreError>;
    /// Cancels a job: at once when queued, at its next progress check when running.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] for an unknown job.
    pub async fn cancel_job(&self, job_id: &JobId) -> Result<CancelOutcome, StoreError>;
    /// Jobs whose lease ran out (their worker died) go back to `queued` after a backoff,
    /// unless they have used `max_attempts`, in which case they fail; any process may
    /// call it, at any time. `at_start` on SQLite takes every running job (the file's one
    /// writing process is starting, so none is alive). Returns (requeued, failed).
    ///
    /// # Errors
    /// Database errors.
    pub async fn requeue_unfinished_jobs(&self, max_attempts: i64, at_start: bool) -> Result<(u64, u64), StoreError>;
    /// One job by its public id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_job(&self, id: &JobId) -> Result<StoredJob, StoreError>;
    /// The fits or sweeps (`kind`) matching `filter`, newest first. A fit comes with its
    /// result; a sweep without (its table can be large: [`Self::get_job`] has it).
    ///
    /// # Errors
    /// Database errors.
    pub async fn list_studies( &self, kind: JobKind, filter: &StudyFilter) -> Result<Vec<StoredJob>, StoreError>;
    /// Number of queued jobs.
    ///
    /// # Errors
    /// Database errors.
    pub async fn queued_jobs(&self) -> Result<i64, StoreError>;
    /// Those of `ids` whose job has reached a final status: what a process's `?wait=`
    /// waiters look up when notifications may have been missed. An id with no job is not
    /// among them: a waiter is registered before its job is stored.
    ///
    /// # Errors
    /// Database errors.
    pub async fn finished_jobs(&self, ids: &[JobId]) -> Result<Vec<JobId>, StoreError>;
}
