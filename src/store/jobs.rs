//! The durable job queue: claim, progress, completion, failure, cancellation, recovery.
//!
//! A run's `status` mirrors its job's and both change in the same transaction. Completion
//! writes the samples, the analysis and `succeeded` together, and only while the job is
//! still `running` in this attempt, so a result is stored exactly once. The queue knows a
//! job's spec only as the JSON text its submitter wrote (the `jobs` module's `JobSpec`).
//!
//! A large sweep is queued as chunks: its own row (the parent, the job clients see,
//! which no worker claims) and one row per chunk, a job of its own over a range of the
//! grid's points, claimed, leased, retried and fenced like any other. A chunk's result is
//! its part of the table. The transaction that stores the last part queues one more child,
//! the assembly, which joins the parts in point order, computes the traces and stores the
//! sweep's result on the parent, marking it succeeded, in its own fenced transaction
//! (which drops the parts: the table is stored once). The
//! parent turns `running` when its first chunk is claimed; its progress is the stored
//! parts over the chunks plus one (the assembly). A chunk that fails after its last
//! attempt fails the parent with its error; cancelling the parent (or its failing) cancels
//! the queued children, and a running child stops at its next heartbeat, which finds its
//! parent no longer running (nothing it stores then counts). Children take part in no list,
//! no count of the queue and no look-up by id: clients see one sweep. Every statement
//! that changes both a child and its parent locks the child first, so concurrent ones on
//! PostgreSQL wait for each other instead of deadlocking, and the counter of stored parts,
//! incremented under the parent's row lock, lets exactly one of two last parts stored at
//! once queue the assembly.

use super::StoreError;
use super::ids::{CourseId, JobId, PersonId, RunId, TeamId};
use super::kinds::{JobKind, JobStatus};
use super::owner::{Owner, Visibility};
use crate::model::excitation::Profile;
use crate::model::spec::Simulation;
use serde_json::Value;
use std::time::Duration;

/// A job to queue: what every new job row holds besides its kind.
#[derive(Debug, Clone, Copy)]
pub struct NewJob<'a> {
    pub id: &'a JobId,
    /// Its specification, as the JSON text its submitter wrote.
    pub spec: &'a str,
    /// It is refused when this many jobs are already waiting.
    pub capacity: usize,
    pub owner: &'a Owner,
    /// The key of a submission that may be retried.
    pub key: Option<&'a SubmissionKey>,
    /// The road profile a fit's or sweep's spec refers to by its stub (see
    /// [`crate::store`]'s profiles), stored with the job.
    pub profile: Option<&'a Profile>,
}

impl<'a> NewJob<'a> {
    /// A job without a key.
    #[must_use]
    pub fn new(id: &'a JobId, spec: &'a str, capacity: usize, owner: &'a Owner) -> Self {
        Self {
            id,
            spec,
            capacity,
            owner,
            key: None,
            profile: None,
        }
    }
}

/// What makes a submission retryable: the digest (SHA-256, hex) of its caller and the
/// `Idempotency-Key` they chose, unique among jobs, and the fingerprint of its request,
/// which a retry must repeat.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SubmissionKey {
    pub key: String,
    pub request: String,
}

/// The job a [`SubmissionKey`] queued.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyedJob {
    pub id: JobId,
    /// A simulation's run.
    pub run_id: Option<RunId>,
    pub status: JobStatus,
    /// The fingerprint of the request it was queued for.
    pub request: String,
}

/// A job as clients see it.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredJob {
    /// Internal order of jobs (newest highest); never served.
    pub(crate) seq: i64,
    pub id: JobId,
    pub kind: JobKind,
    /// The run a simulation job computes; `None` for fits and sweeps.
    pub run_id: Option<RunId>,
    pub status: JobStatus,
    pub progress: f64,
    pub attempts: i64,
    pub cancel_requested: bool,
    pub error: Option<String>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// The outcome of a fit or sweep.
    pub result: Option<Value>,
    /// The course, team and author of the job.
    pub owner: Owner,
}

#[derive(Debug)]
pub(super) struct JobRow {
    pub(super) seq: i64,
    pub(super) id: JobId,
    pub(super) kind: JobKind,
    pub(super) run_id: Option<RunId>,
    pub(super) status: JobStatus,
    pub(super) progress: f64,
    pub(super) attempts: i64,
    pub(super) cancel_requested: bool,
    pub(super) error: Option<String>,
    pub(super) created_at: String,
    pub(super) started_at: Option<String>,
    pub(super) finished_at: Option<String>,
    pub(super) result: Option<String>,
    pub(super) course_id: Option<CourseId>,
    pub(super) team_id: Option<TeamId>,
    pub(super) author_id: Option<PersonId>,
}

impl JobRow {
    pub(super) fn decode(self) -> Result<StoredJob, StoreError> {
        let result = self
            .result
            .as_deref()
            .map(serde_json::from_str)
            .transpose()
            .map_err(|e| StoreError::Corrupt(format!("result of job {}: {e}", self.id)))?;
        Ok(StoredJob {
            seq: self.seq,
            id: self.id,
            kind: self.kind,
            run_id: self.run_id,
            status: self.status,
            progress: self.progress,
            attempts: self.attempts,
            cancel_requested: self.cancel_requested,
            error: self.error,
            created_at: self.created_at,
            started_at: self.started_at,
            finished_at: self.finished_at,
            result,
            owner: Owner {
                course: self.course_id,
                team: self.team_id,
                author: self.author_id,
            },
        })
    }
}

/// A worker claiming its next job: its id and how long the lease of what it claims runs.
#[derive(Debug, Clone, Copy)]
pub struct NextClaim<'a> {
    pub worker_id: &'a str,
    pub lease: Duration,
}

/// A job a worker has claimed.
#[derive(Debug, Clone)]
pub struct ClaimedJob {
    pub(crate) seq: i64,
    pub id: JobId,
    pub kind: JobKind,
    pub(crate) run_seq: Option<i64>,
    /// Set by the statement after the claim, which marks the run `running` too.
    pub run_id: Option<RunId>,
    pub attempts: i64,
    /// The spec as its submitter wrote it.
    pub spec: String,
    /// The name the job's lease is held under: its worker's id and the claim's number.
    pub(crate) worker_id: String,
    pub(crate) parent_seq: Option<i64>,
    /// The sweep a chunk is part of, marked running by a statement after the claim.
    pub parent: Option<ParentJob>,
    /// The digest of the road profile its spec refers to (a chunk's or assembly's: its
    /// sweep's), read with [`crate::store::Store::job_profile`].
    pub(crate) profile: Option<String>,
}

/// The sweep a claimed chunk is part of (see [`crate::store`]'s chunked sweeps): the
/// job clients see, whose spec is the whole sweep's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParentJob {
    pub id: JobId,
    pub spec: String,
}

/// A run produced by a study (a fitted model's run, a sweep point's trace), stored when
/// the study completes.
#[derive(Debug, Clone)]
pub struct StudyRun<'a> {
    pub run_id: RunId,
    pub simulation: Simulation,
    pub channels: Vec<(&'a str, &'a [f64])>,
    pub analysis: Value,
}

/// What a cancel request did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CancelOutcome {
    /// A queued job was cancelled at once.
    Cancelled,
    /// A running job was asked to stop; it stops at its next progress check.
    Requested,
    /// The job had already finished; nothing changed.
    AlreadyFinished,
}

/// Filters of the fits and sweeps lists.
#[derive(Debug, Clone, Default)]
pub struct StudyFilter {
    pub status: Option<JobStatus>,
    /// Which studies the caller may see.
    pub visibility: Visibility,
    /// Only jobs older than this `seq` (the cursor).
    pub before_seq: Option<i64>,
    pub limit: i64,
}

impl StoredJob {
    /// The job's place in the order of jobs (newest highest), for pagination cursors.
    #[must_use]
    pub fn seq(&self) -> i64 {
        self.seq
    }
}
