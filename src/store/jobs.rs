//! The durable job queue: claim, progress, completion, failure, cancellation, recovery.
//!
//! A run's `status` mirrors its job's and both change in the same transaction. Completion
//! writes the samples, the analysis and `succeeded` together, and only while the job is
//! still `running` in this attempt, so a result is stored exactly once. The queue knows a
//! job's spec only as the JSON text its submitter wrote (the `jobs` module's `JobSpec`).

use super::ids::{CourseId, JobId, PersonId, RunId, TeamId};
use super::kinds::{JobKind, JobStatus, RunStatus};
use super::owner::{OWNER_COLUMNS, OWNER_VALUES, Owner, Visibility, push_visibility};
use super::runs::{insert_channels, insert_simulation_row};
use super::{NOW, Store, StoreError};
use crate::model::spec::Simulation;
use serde_json::Value;
use sqlx::sqlite::SqliteRow;
use sqlx::{FromRow, QueryBuilder, Row, Sqlite};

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
struct JobRow {
    seq: i64,
    id: JobId,
    kind: JobKind,
    run_id: Option<RunId>,
    status: JobStatus,
    progress: f64,
    attempts: i64,
    cancel_requested: bool,
    error: Option<String>,
    created_at: String,
    started_at: Option<String>,
    finished_at: Option<String>,
    result: Option<String>,
    course_id: Option<CourseId>,
    team_id: Option<TeamId>,
    author_id: Option<PersonId>,
}

impl FromRow<'_, SqliteRow> for JobRow {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            seq: row.try_get("seq")?,
            id: row.try_get("id")?,
            kind: row.try_get("kind")?,
            run_id: row.try_get("run_id")?,
            status: row.try_get("status")?,
            progress: row.try_get("progress")?,
            attempts: row.try_get("attempts")?,
            cancel_requested: row.try_get("cancel_requested")?,
            error: row.try_get("error")?,
            created_at: row.try_get("created_at")?,
            started_at: row.try_get("started_at")?,
            finished_at: row.try_get("finished_at")?,
            result: row.try_get("result")?,
            course_id: row.try_get("course_id")?,
            team_id: row.try_get("team_id")?,
            author_id: row.try_get("author_id")?,
        })
    }
}

impl StoredJob {
    /// The job's place in the order of jobs (newest highest), for pagination cursors.
    #[must_use]
    pub fn seq(&self) -> i64 {
        self.seq
    }
}

impl JobRow {
    fn decode(self) -> Result<StoredJob, StoreError> {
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

/// A job a worker has claimed.
#[derive(Debug, Clone)]
pub struct ClaimedJob {
    pub(crate) seq: i64,
    pub id: JobId,
    pub kind: JobKind,
    pub(crate) run_seq: Option<i64>,
    /// Read in a second statement, from `run_seq`, once the job is claimed.
    pub run_id: Option<RunId>,
    pub attempts: i64,
    /// The spec as its submitter wrote it.
    pub spec: String,
}

impl FromRow<'_, SqliteRow> for ClaimedJob {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            seq: row.try_get("seq")?,
            id: row.try_get("id")?,
            kind: row.try_get("kind")?,
            run_seq: row.try_get("run_seq")?,
            run_id: None,
            attempts: row.try_get("attempts")?,
            spec: row.try_get("spec")?,
        })
    }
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

const JOB_COLUMNS: &str = "j.seq, j.id, j.kind, r.id as run_id, j.status, j.progress, \
    j.attempts, j.cancel_requested, j.error, j.created_at, j.started_at, j.finished_at, \
    co.id as course_id, tm.id as team_id, pa.id as author_id";

/// The jobs with their run (simulations) and owner.
const JOB_SOURCES: &str = "jobs j left join runs r on r.seq = j.run_seq \
    left join courses co on co.seq = j.course_seq left join teams tm on tm.seq = j.team_seq \
    left join people pa on pa.seq = j.author_seq";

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

/// Refuses a new job, inside its write transaction, when `capacity` jobs are waiting.
pub(super) async fn ensure_room(
    tx: &mut sqlx::SqliteConnection,
    capacity: usize,
) -> Result<(), StoreError> {
    let waiting: i64 = sqlx::query_scalar("select count(*) from jobs where status = 'queued'")
        .fetch_one(&mut *tx)
        .await?;
    if waiting as usize >= capacity {
        return Err(StoreError::QueueFull { capacity });
    }
    Ok(())
}

impl Store {
    /// Claims the oldest queued job, marking it and its run `running`.
    ///
    /// # Errors
    /// Database errors.
    pub async fn claim_next_job(&self) -> Result<Option<ClaimedJob>, StoreError> {
        let mut tx = self.write.begin().await?;
        let mut job: Option<ClaimedJob> = sqlx::query_as(&format!(
            "update jobs set status = 'running', attempts = attempts + 1, started_at = {NOW}, \
             progress = 0 \
             where seq = (select seq from jobs where status = 'queued' order by seq limit 1) \
             returning seq, id, kind, run_seq, attempts, spec"
        ))
        .fetch_optional(&mut *tx)
        .await?;
        if let Some(job) = &mut job
            && let Some(run_seq) = job.run_seq
        {
            job.run_id = Some(
                sqlx::query_scalar("update runs set status = 'running' where seq = ? returning id")
                    .bind(run_seq)
                    .fetch_one(&mut *tx)
                    .await?,
            );
        }
        tx.commit().await?;
        Ok(job)
    }

    /// Records progress (0–1) of a running job; returns whether a cancel was requested.
    ///
    /// # Errors
    /// Database errors.
    pub async fn set_progress(&self, job: &ClaimedJob, progress: f64) -> Result<bool, StoreError> {
        let cancel: Option<bool> = sqlx::query_scalar(
            "update jobs set progress = ? where seq = ? and status = 'running' \
             returning cancel_requested",
        )
        .bind(progress.clamp(0.0, 1.0))
        .bind(job.seq)
        .fetch_optional(&self.write)
        .await?;
        // A job that is gone (its run deleted) or no longer running should stop too.
        Ok(cancel.unwrap_or(true))
    }

    /// Stores the results of a running job and marks it `succeeded`. Returns `false` (and
    /// stores nothing) when the job is no longer running: cancelled, deleted or requeued.
    ///
    /// # Errors
    /// Database errors.
    pub async fn complete_simulation(
        &self,
        job: &ClaimedJob,
        channels: &[(&str, &[f64])],
        analysis: &Value,
        n_samples: usize,
    ) -> Result<bool, StoreError> {
        let mut tx = self.write.begin().await?;
        let done = sqlx::query(&format!(
            "update jobs set status = 'succeeded', progress = 1, finished_at = {NOW} \
             where seq = ? and status = 'running' and attempts = ?"
        ))
        .bind(job.seq)
        .bind(job.attempts)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() == 0 {
            return Ok(false);
        }
        let run_seq = job
            .run_seq
            .ok_or_else(|| StoreError::Corrupt(format!("simulation job {} has no run", job.id)))?;
        insert_channels(&mut tx, run_seq, channels).await?;
        sqlx::query(&format!(
            "update runs set status = 'succeeded', finished_at = {NOW}, analysis = ?, \
             n_samples = ? where seq = ?"
        ))
        .bind(analysis.to_string())
        .bind(n_samples as i64)
        .bind(run_seq)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(true)
    }

    /// Queues a fit or sweep (`kind`) with its spec, unless `capacity` jobs are already
    /// waiting. Returns the job's public id.
    ///
    /// # Errors
    /// [`StoreError::QueueFull`] at capacity; database errors.
    pub async fn insert_study(
        &self,
        id: &JobId,
        kind: JobKind,
        spec_json: &str,
        capacity: usize,
        owner: &Owner,
    ) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        ensure_room(&mut tx, capacity).await?;
        sqlx::query(&format!(
            "insert into jobs (id, kind, status, spec, created_at, {OWNER_COLUMNS}) \
             values (?, ?, 'queued', ?, {NOW}, {OWNER_VALUES})"
        ))
        .bind(id)
        .bind(kind)
        .bind(spec_json)
        .bind(owner.course.as_ref())
        .bind(owner.team.as_ref())
        .bind(owner.author.as_ref())
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(())
    }

    /// Stores a study's result and the runs it produced, and marks it `succeeded`,
    /// all in one transaction. Returns `false` (storing nothing) when the job is no longer
    /// running in this attempt.
    ///
    /// # Errors
    /// Database errors.
    pub async fn complete_study(
        &self,
        job: &ClaimedJob,
        result_json: &str,
        runs: &[StudyRun<'_>],
    ) -> Result<bool, StoreError> {
        let mut tx = self.write.begin().await?;
        let done = sqlx::query(&format!(
            "update jobs set status = 'succeeded', progress = 1, finished_at = {NOW}, result = ? \
             where seq = ? and status = 'running' and attempts = ?"
        ))
        .bind(result_json)
        .bind(job.seq)
        .bind(job.attempts)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() == 0 {
            return Ok(false);
        }
        for run in runs {
            let run_seq = insert_simulation_row(
                &mut tx,
                &run.run_id,
                &run.simulation,
                RunStatus::Succeeded,
                &Owner::NONE,
            )
            .await?;
            // A study's runs belong to whoever owns the study.
            sqlx::query(&format!(
                "update runs set finished_at = {NOW}, analysis = ?, \
                 ({OWNER_COLUMNS}) = (select {OWNER_COLUMNS} from jobs where seq = ?) \
                 where seq = ?"
            ))
            .bind(run.analysis.to_string())
            .bind(job.seq)
            .bind(run_seq)
            .execute(&mut *tx)
            .await?;
            insert_channels(&mut tx, run_seq, &run.channels).await?;
        }
        tx.commit().await?;
        Ok(true)
    }

    /// Ends a running job with `status` (failed or cancelled) and a reason.
    ///
    /// # Errors
    /// Database errors.
    pub async fn finish_job_unsuccessfully(
        &self,
        job: &ClaimedJob,
        status: JobStatus,
        reason: &str,
    ) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        let done = sqlx::query(&format!(
            "update jobs set status = ?, error = ?, finished_at = {NOW} \
             where seq = ? and status = 'running'"
        ))
        .bind(status)
        .bind(reason)
        .bind(job.seq)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() > 0 {
            sqlx::query(&format!(
                "update runs set status = ?, error = ?, finished_at = {NOW} where seq = ?"
            ))
            .bind(status)
            .bind(reason)
            .bind(job.run_seq)
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(())
    }

    /// Puts a job this process claimed back in the queue, with its run: the server is
    /// stopping and the job stopped cooperatively (or had not started). The attempt is
    /// given back: `max_attempts` counts the attempts that died with their process (a
    /// job that may be what kills it), and this one did not. Returns `false` when the job
    /// was no longer running in this attempt.
    ///
    /// # Errors
    /// Database errors.
    pub async fn requeue_job(&self, job: &ClaimedJob) -> Result<bool, StoreError> {
        let mut tx = self.write.begin().await?;
        let done = sqlx::query(
            "update jobs set status = 'queued', progress = 0, started_at = null, \
             attempts = max(attempts - 1, 0) \
             where seq = ? and status = 'running' and attempts = ?",
        )
        .bind(job.seq)
        .bind(job.attempts)
        .execute(&mut *tx)
        .await?;
        let requeued = done.rows_affected() > 0;
        if requeued && let Some(run_seq) = job.run_seq {
            sqlx::query("update runs set status = 'queued' where seq = ?")
                .bind(run_seq)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(requeued)
    }

    /// Cancels a job: at once when queued, at its next progress check when running.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] for an unknown job.
    pub async fn cancel_job(&self, job_id: &JobId) -> Result<CancelOutcome, StoreError> {
        let mut tx = self.write.begin().await?;
        let (seq, run_seq, status): (i64, Option<i64>, JobStatus) =
            sqlx::query_as("select seq, run_seq, status from jobs where id = ?")
                .bind(job_id)
                .fetch_one(&mut *tx)
                .await?;
        let outcome = match status {
            JobStatus::Queued => {
                sqlx::query(&format!(
                    "update jobs set status = 'cancelled', error = 'cancelled by request', \
                     finished_at = {NOW} where seq = ?"
                ))
                .bind(seq)
                .execute(&mut *tx)
                .await?;
                sqlx::query(&format!(
                    "update runs set status = 'cancelled', error = 'cancelled by request', \
                     finished_at = {NOW} where seq = ?"
                ))
                .bind(run_seq)
                .execute(&mut *tx)
                .await?;
                CancelOutcome::Cancelled
            }
            JobStatus::Running => {
                sqlx::query("update jobs set cancel_requested = 1 where seq = ?")
                    .bind(seq)
                    .execute(&mut *tx)
                    .await?;
                CancelOutcome::Requested
            }
            _ => CancelOutcome::AlreadyFinished,
        };
        tx.commit().await?;
        Ok(outcome)
    }

    /// On start: jobs left `running` by a dead process go back to `queued`, unless they
    /// have used `max_attempts`, in which case they fail. Returns (requeued, failed).
    ///
    /// # Errors
    /// Database errors.
    pub async fn requeue_unfinished_jobs(
        &self,
        max_attempts: i64,
    ) -> Result<(u64, u64), StoreError> {
        let mut tx = self.write.begin().await?;
        let reason = format!("gave up after {max_attempts} attempts that did not finish");
        let failed = sqlx::query(&format!(
            "update jobs set status = 'failed', error = ?, finished_at = {NOW} \
             where status = 'running' and attempts >= ?"
        ))
        .bind(&reason)
        .bind(max_attempts)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        let requeued =
            sqlx::query("update jobs set status = 'queued', progress = 0 where status = 'running'")
                .execute(&mut *tx)
                .await?
                .rows_affected();
        sqlx::query(
            "update runs set status = (select j.status from jobs j where j.run_seq = runs.seq), \
             error = (select j.error from jobs j where j.run_seq = runs.seq) \
             where status = 'running'",
        )
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok((requeued, failed))
    }

    /// One job by its public id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_job(&self, id: &JobId) -> Result<StoredJob, StoreError> {
        let row: JobRow = sqlx::query_as(&format!(
            "select {JOB_COLUMNS}, j.result from {JOB_SOURCES} where j.id = ?"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?;
        row.decode()
    }

    /// The fits or sweeps (`kind`) matching `filter`, newest first. A fit comes with its
    /// result; a sweep without (its table can be large: [`Self::get_job`] has it).
    ///
    /// # Errors
    /// Database errors.
    pub async fn list_studies(
        &self,
        kind: JobKind,
        filter: &StudyFilter,
    ) -> Result<Vec<StoredJob>, StoreError> {
        let result = if kind == JobKind::Sweep {
            "null as result"
        } else {
            "j.result"
        };
        let mut q = QueryBuilder::<Sqlite>::new(format!(
            "select {JOB_COLUMNS}, {result} from {JOB_SOURCES} where j.kind = "
        ));
        q.push_bind(kind);
        if let Some(status) = filter.status {
            q.push(" and j.status = ").push_bind(status);
        }
        push_visibility(&mut q, &filter.visibility, "j");
        if let Some(cursor) = filter.before_seq {
            q.push(" and j.seq < ").push_bind(cursor);
        }
        q.push(" order by j.seq desc limit ")
            .push_bind(filter.limit);
        let rows: Vec<JobRow> = q.build_query_as().fetch_all(&self.read).await?;
        rows.into_iter().map(JobRow::decode).collect()
    }

    /// Number of queued jobs.
    ///
    /// # Errors
    /// Database errors.
    pub async fn queued_jobs(&self) -> Result<i64, StoreError> {
        Ok(
            sqlx::query_scalar("select count(*) from jobs where status = 'queued'")
                .fetch_one(&self.read)
                .await?,
        )
    }
}
