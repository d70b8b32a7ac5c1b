//! The queries of [`crate::store::jobs`]'s rows, compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::chunks::{end_orphan, end_sweep};
use super::dialect::*;
use super::owner::{OWNER_COLUMNS, OWNER_VALUES, push_visibility};
use super::leases::Claim;
use super::profiles::insert_profile;
use super::runs::{encode_channels, insert_channels, insert_simulation_row};
use super::statements::{Statements, returned_by};
use crate::store::profiles::ProfileBlobs;
use crate::store::ids::JobId;
use crate::store::jobs::*;
use crate::store::kinds::{JobKind, JobStatus, RunStatus};
use crate::store::owner::Owner;
use crate::store::{CANCELLED_REASON, DONE_CHANNEL, QUEUED_CHANNEL, StoreError};
use serde_json::Value;
use sqlx::{FromRow, QueryBuilder, Row};

impl FromRow<'_, DbRow> for JobRow {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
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

impl FromRow<'_, DbRow> for ClaimedJob {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
        Ok(Self {
            seq: row.try_get("seq")?,
            id: row.try_get("id")?,
            kind: row.try_get("kind")?,
            run_seq: row.try_get("run_seq")?,
            run_id: None,
            attempts: row.try_get("attempts")?,
            spec: row.try_get("spec")?,
            worker_id: row.try_get("worker_id")?,
            parent_seq: row.try_get("parent_seq")?,
            parent: None,
            profile: row.try_get("profile_digest")?,
        })
    }
}

/// A running chunked sweep's progress is its parts' (each chunk's own, and the assembly's)
/// over their number; any other job's is its own.
const JOB_COLUMNS: &str = "j.seq, j.id, j.kind, r.id as run_id, j.status, \
    case when j.chunks is null or j.status <> 'running' then j.progress \
    else (select coalesce(sum(c.progress), 0) from jobs c where c.parent_seq = j.seq) \
    / (j.chunks + 1) end as progress, \
    j.attempts, j.cancel_requested, j.error, j.created_at, j.started_at, j.finished_at, \
    co.id as course_id, tm.id as team_id, pa.id as author_id";

/// The jobs with their run (simulations) and owner.
const JOB_SOURCES: &str = "jobs j left join runs r on r.seq = j.run_seq \
    left join courses co on co.seq = j.course_seq left join teams tm on tm.seq = j.team_seq \
    left join people pa on pa.seq = j.author_seq";

/// The number of queued jobs clients see (a chunked sweep's children are parts of one).
pub(super) const QUEUED: &str =
    "(select count(*) from jobs where status = 'queued' and parent_seq is null)";

/// The columns of a new job that [`job_values`] binds, and their placeholders.
pub(super) const NEW_JOB_COLUMNS: &str = "id, spec, idempotency_key, request_digest";
pub(super) const NEW_JOB_VALUES: &str = "?, ?, ?, ?";

/// Binds a new job's id, spec and key (see [`NEW_JOB_COLUMNS`]).
pub(super) fn job_values<'q>(q: JobQuery<'q>, job: &NewJob<'q>) -> JobQuery<'q> {
    q.bind(job.id)
        .bind(job.spec)
        .bind(job.key.map(|k| k.key.as_str()))
        .bind(job.key.map(|k| k.request.as_str()))
}

/// A statement inserting a job.
pub(super) type JobQuery<'q> =
    sqlx::query::Query<'q, Db, <Db as sqlx::Database>::Arguments<'q>>;

/// A unique key taken: another submission with this key was committed first.
pub(super) fn key_taken(e: sqlx::Error) -> StoreError {
    crate::store::conflict_on_unique(|| "idempotency key".into())(e)
}

/// The blobs of a study's road profile (see [`NewJob::profile`]), encoded before the
/// write transaction that stores them.
pub(super) async fn study_profile(job: &NewJob<'_>) -> Result<Option<ProfileBlobs>, StoreError> {
    match job.profile {
        Some(profile) => ProfileBlobs::of_profile_blocking(profile).await.map(Some),
        None => Ok(None),
    }
}

/// Inserts a queued fit or sweep (with `chunks` when it is queued as chunks), and the road
/// profile its spec refers to unless it is stored already; its `seq`. The queue's room is
/// checked in the insert itself, as for simulations.
///
/// # Errors
/// [`StoreError::QueueFull`] when `job.capacity` jobs are waiting (nothing inserted).
pub(super) async fn insert_study_row(
    tx: &mut DbConnection,
    job: &NewJob<'_>,
    (kind, chunks): (JobKind, Option<usize>),
    profile: Option<&ProfileBlobs>,
) -> Result<i64, StoreError> {
    lock_queue(&mut *tx).await?;
    if let Some(profile) = profile {
        insert_profile(tx, profile).await?;
    }
    let sql = format!(
        "insert into jobs ({NEW_JOB_COLUMNS}, kind, status, chunks, profile_digest, \
         created_at, {OWNER_COLUMNS}) select {NEW_JOB_VALUES}, ?, 'queued', ?, ?, {NOW}, \
         {OWNER_VALUES} where {QUEUED} < ? returning seq"
    );
    let row = job_values(query(&sql), job)
        .bind(kind)
        .bind(chunks.map(|n| n as i64))
        .bind(profile.map(|p| p.digest.as_str()))
        .bind(job.owner.course.as_ref())
        .bind(job.owner.team.as_ref())
        .bind(job.owner.author.as_ref())
        .bind(capacity_bound(job))
        .fetch_optional(&mut *tx)
        .await
        .map_err(key_taken)?;
    let row = row.ok_or(StoreError::QueueFull {
        capacity: job.capacity,
    })?;
    Ok(row.try_get(0)?)
}

/// `job.capacity` as the bound of a room check (`{QUEUED} < ?`).
pub(super) fn capacity_bound(job: &NewJob<'_>) -> i64 {
    i64::try_from(job.capacity).unwrap_or(i64::MAX)
}

/// `seq = … and …`: the row of `jobs` is `job`, running, in this attempt of this worker.
fn push_fence<'a>(q: &mut QueryBuilder<'a, Db>, job: &'a ClaimedJob) {
    q.push(" seq = ")
        .push_bind(job.seq)
        .push(" and status = 'running' and attempts = ")
        .push_bind(job.attempts)
        .push(" and worker_id = ")
        .push_bind(job.worker_id.as_str());
}

/// `exists (…)`: `job` is running, in this attempt of this worker.
fn held_by<'a>(q: &mut QueryBuilder<'a, Db>, job: &'a ClaimedJob) {
    q.push(" exists (select 1 from jobs where");
    push_fence(q, job);
    q.push(")");
}

impl Backend {
    pub async fn complete_simulation(
        &self,
        job: &ClaimedJob,
        channels: &[(&str, &[f64])],
        analysis: &Value,
        n_samples: usize,
        next: Option<NextClaim<'_>>,
    ) -> Result<Option<ClaimedJob>, StoreError> {
        let run_seq = job
            .run_seq
            .ok_or_else(|| StoreError::Corrupt(format!("simulation job {} has no run", job.id)))?;
        let (channels, analysis) = (encode_channels(channels), analysis.to_string());
        // The samples and the run are stored only while the job is still this worker's
        // attempt, running, and the job is marked done last: all three change, or none.
        let mut statements = Statements::new();
        let run = statements.then(&format!(
            "update runs set status = 'succeeded', finished_at = {NOW}, analysis = "
        ));
        run.push_bind(analysis.as_str())
            .push(", n_samples = ")
            .push_bind(n_samples as i64)
            .push(" where seq = ")
            .push_bind(run_seq)
            .push(" and");
        held_by(run, job);
        if !channels.is_empty() {
            let insert = statements
                .then("insert into run_channels (run_seq, name, data) select * from (");
            insert.push_values(&channels, |mut row, (name, blob)| {
                row.push_bind(run_seq)
                    .push_bind(*name)
                    .push_bind(blob.as_slice());
            });
            insert.push(") as c where");
            held_by(insert, job);
        }
        let done = statements.then(&format!(
            "update jobs set status = 'succeeded', progress = 1, finished_at = {NOW} where"
        ));
        push_fence(done, job);
        done.push(" returning seq as done_seq");
        // The next job is claimed in the same batch, whether this one was stored or not.
        let claim = next.map(Claim::new);
        if let Some(claim) = &claim {
            claim.push(&mut statements);
        }
        let mut tx = self.write.begin().await?;
        let rows = statements.run(&mut tx).await?;
        if returned_by(&rows, "done_seq").next().is_some() {
            notify(&mut tx, DONE_CHANNEL, job.id.as_str()).await?;
        }
        tx.commit().await?;
        Claim::claimed(&rows)
    }

    pub async fn insert_study(&self, job: &NewJob<'_>, kind: JobKind) -> Result<(), StoreError> {
        let profile = study_profile(job).await?;
        let mut tx = self.write.begin().await?;
        insert_study_row(&mut tx, job, (kind, None), profile.as_ref()).await?;
        notify(&mut tx, QUEUED_CHANNEL, "").await?;
        tx.commit().await.map_err(crate::store::unconfirmed)?;
        Ok(())
    }

    pub async fn job_by_key(&self, key: &str) -> Result<Option<KeyedJob>, StoreError> {
        let row = query(
            "select j.id, r.id as run_id, j.status, j.request_digest from jobs j \
             left join runs r on r.seq = j.run_seq where j.idempotency_key = ?",
        )
        .bind(key)
        .fetch_optional(&mut *self.write.acquire().await?)
        .await?;
        row.map(|row| {
            Ok(KeyedJob {
                id: row.try_get("id")?,
                run_id: row.try_get("run_id")?,
                status: row.try_get("status")?,
                request: row.try_get("request_digest")?,
            })
        })
        .transpose()
    }

    pub async fn complete_study(
        &self,
        job: &ClaimedJob,
        result_json: &str,
        runs: &[StudyRun<'_>],
    ) -> Result<bool, StoreError> {
        // Encoded before the transaction: the single writer is not held meanwhile.
        let encoded: Vec<_> = runs
            .iter()
            .map(|r| {
                let profile = ProfileBlobs::of_excitation(&r.simulation.spec.excitation);
                (profile, encode_channels(&r.channels), r.analysis.to_string())
            })
            .collect();
        let mut tx = self.write.begin().await?;
        // A chunked sweep's assembly stores the result on the sweep, not on itself.
        let done = query(&format!(
            "update jobs set status = 'succeeded', progress = 1, finished_at = {NOW}, result = ? \
             where seq = ? and status = 'running' and attempts = ? and worker_id = ?"
        ))
        .bind(job.parent_seq.is_none().then_some(result_json))
        .bind(job.seq)
        .bind(job.attempts)
        .bind(&job.worker_id)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() == 0 {
            return Ok(false);
        }
        let (owner_seq, done_id) = match job.parent_seq {
            None => (job.seq, job.id.clone()),
            Some(parent_seq) => {
                let parent: Option<JobId> = query_scalar(&format!(
                    "update jobs set status = 'succeeded', progress = 1, finished_at = {NOW}, \
                     result = ? where seq = ? and status = 'running' returning id"
                ))
                .bind(result_json)
                .bind(parent_seq)
                .fetch_optional(&mut *tx)
                .await?;
                let Some(parent) = parent else {
                    // The sweep was cancelled or failed meanwhile.
                    end_orphan(&mut tx, job).await?;
                    tx.commit().await?;
                    return Ok(false);
                };
                // The table is stored once: on the sweep, no longer in its parts.
                query("update jobs set result = null where parent_seq = ? and chunk is not null")
                    .bind(parent_seq)
                    .execute(&mut *tx)
                    .await?;
                (parent_seq, parent)
            }
        };
        for (run, (profile, channels, analysis)) in runs.iter().zip(&encoded) {
            let run_seq = insert_simulation_row(
                &mut tx,
                &run.run_id,
                (&run.simulation, profile.as_ref()),
                RunStatus::Succeeded,
                &Owner::NONE,
            )
            .await?;
            // A study's runs belong to whoever owns the study.
            query(&format!(
                "update runs set finished_at = {NOW}, analysis = ?, \
                 ({OWNER_COLUMNS}) = (select {OWNER_COLUMNS} from jobs where seq = ?) \
                 where seq = ?"
            ))
            .bind(analysis)
            .bind(owner_seq)
            .bind(run_seq)
            .execute(&mut *tx)
            .await?;
            insert_channels(&mut tx, run_seq, channels).await?;
        }
        notify(&mut tx, DONE_CHANNEL, done_id.as_str()).await?;
        tx.commit().await?;
        Ok(true)
    }

    pub async fn finish_job_unsuccessfully(
        &self,
        job: &ClaimedJob,
        status: JobStatus,
        reason: &str,
    ) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        let done = query(&format!(
            "update jobs set status = ?, error = ?, finished_at = {NOW} \
             where seq = ? and status = 'running' and attempts = ? and worker_id = ?"
        ))
        .bind(status)
        .bind(reason)
        .bind(job.seq)
        .bind(job.attempts)
        .bind(&job.worker_id)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() > 0 {
            notify(&mut tx, DONE_CHANNEL, job.id.as_str()).await?;
            query(&format!(
                "update runs set status = ?, error = ?, finished_at = {NOW} where seq = ?"
            ))
            .bind(status)
            .bind(reason)
            .bind(job.run_seq)
            .execute(&mut *tx)
            .await?;
            // A chunk that failed fails its sweep with its reason.
            if let Some(parent_seq) = job.parent_seq {
                end_sweep(&mut tx, parent_seq, status, reason).await?;
            }
        }
        tx.commit().await?;
        Ok(())
    }

    pub async fn requeue_job(&self, job: &ClaimedJob) -> Result<bool, StoreError> {
        let mut tx = self.write.begin().await?;
        let done = query(
            "update jobs set status = 'queued', progress = 0, started_at = null, \
             attempts = case when attempts > 0 then attempts - 1 else 0 end, \
             worker_id = null, lease_until = null \
             where seq = ? and status = 'running' and attempts = ? and worker_id = ?",
        )
        .bind(job.seq)
        .bind(job.attempts)
        .bind(&job.worker_id)
        .execute(&mut *tx)
        .await?;
        let requeued = done.rows_affected() > 0;
        if requeued {
            notify(&mut tx, QUEUED_CHANNEL, "").await?;
        }
        if requeued && let Some(run_seq) = job.run_seq {
            query("update runs set status = 'queued' where seq = ?")
                .bind(run_seq)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(requeued)
    }

    pub async fn cancel_job(&self, job_id: &JobId) -> Result<CancelOutcome, StoreError> {
        let mut tx = self.write.begin().await?;
        // Locked: a worker claiming the job meanwhile waits, so a job read as queued is
        // cancelled as queued (on SQLite the single writer is alone anyway).
        let (seq, run_seq, status, chunks): (i64, Option<i64>, JobStatus, Option<i64>) =
            query_as(&format!(
                "select seq, run_seq, status, chunks from jobs \
                 where id = ? and parent_seq is null{FOR_UPDATE}"
            ))
            .bind(job_id)
            .fetch_one(&mut *tx)
            .await?;
        let outcome = match status {
            // A chunked sweep ends at once; its running chunks stop at their next heartbeat.
            JobStatus::Queued | JobStatus::Running if chunks.is_some() => {
                end_sweep(&mut tx, seq, JobStatus::Cancelled, CANCELLED_REASON).await?;
                CancelOutcome::Cancelled
            }
            JobStatus::Queued => {
                query(&format!(
                    "update jobs set status = 'cancelled', error = ?, finished_at = {NOW} \
                     where seq = ?"
                ))
                .bind(CANCELLED_REASON)
                .bind(seq)
                .execute(&mut *tx)
                .await?;
                query(&format!(
                    "update runs set status = 'cancelled', error = ?, finished_at = {NOW} \
                     where seq = ?"
                ))
                .bind(CANCELLED_REASON)
                .bind(run_seq)
                .execute(&mut *tx)
                .await?;
                notify(&mut tx, DONE_CHANNEL, job_id.as_str()).await?;
                CancelOutcome::Cancelled
            }
            JobStatus::Running => {
                query("update jobs set cancel_requested = true where seq = ?")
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

    pub async fn get_job(&self, id: &JobId) -> Result<StoredJob, StoreError> {
        let row: JobRow = query_as(&format!(
            "select {JOB_COLUMNS}, j.result from {JOB_SOURCES} \
             where j.id = ? and j.parent_seq is null"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?;
        row.decode()
    }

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
        let mut q = QueryBuilder::<Db>::new(format!(
            "select {JOB_COLUMNS}, {result} from {JOB_SOURCES} \
             where j.parent_seq is null and j.kind = "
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

    pub async fn queued_jobs(&self) -> Result<i64, StoreError> {
        Ok(
            query_scalar(&format!("select {QUEUED}"))
                .fetch_one(&self.read)
                .await?,
        )
    }
}
