//! The queue's leases: claiming a job for a worker until a time its heartbeat moves
//! forward, and queuing again (or failing, after the last attempt) the jobs whose lease
//! ran out because their worker died. Every statement that changes a running job is
//! fenced by its worker and attempt, so a worker that lost its lease changes nothing.

use super::Backend;
use super::chunks::end_sweep;
use super::dialect::*;
use super::statements::{Statements, returned_by};
use crate::store::ids::JobId;
use crate::store::jobs::{ClaimedJob, NextClaim, ParentJob};
use crate::store::kinds::JobStatus;
use crate::store::{DONE_CHANNEL, QUEUED_CHANNEL, StoreError, plus};
use sqlx::{FromRow, Row};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

/// The wait before a job whose worker died is claimed again: 2 s after its first attempt,
/// doubling with each one, at most a minute.
fn backoff(attempts: i64) -> Duration {
    let doublings = u32::try_from(attempts.clamp(1, 6) - 1).unwrap_or(0);
    Duration::from_secs(2 << doublings).min(Duration::from_secs(60))
}

/// A running job whose lease ran out: its `seq`, attempts, run, public id and sweep.
type Abandoned = (i64, i64, Option<i64>, JobId, Option<i64>);

/// Claims told apart from each other within this process (see [`Claim`]).
static CLAIMS: AtomicU64 = AtomicU64::new(0);

/// A claim of the oldest due job for a worker, as statements run inside a write
/// transaction (see [`crate::store::Store::claim_next_job`]), after others of the same
/// batch if need be.
///
/// The claimed job is held under a name of its own, the worker's and a number no other
/// claim of this process takes, so the statements after the claim find it again from the
/// database alone: the claim's run and a chunk's sweep turn `running` in the same round
/// trip, without waiting for the claim's answer.
pub(super) struct Claim {
    holder: String,
    lease: String,
}

impl Claim {
    pub(super) fn new(NextClaim { worker_id, lease }: NextClaim<'_>) -> Self {
        let n = CLAIMS.fetch_add(1, Ordering::Relaxed);
        Self {
            holder: format!("{worker_id}#{n}"),
            lease: plus(lease),
        }
    }

    /// Appends the claim's statements to `statements`.
    pub(super) fn push<'a>(&'a self, statements: &mut Statements<'a>) {
        let (before, after) = NOW_PLUS.split_once('?').unwrap_or((NOW_PLUS, ""));
        // The attempt counts from the claim: a job that takes its process down has used it.
        statements
            .then(&format!(
                "update jobs set status = 'running', attempts = attempts + 1, \
                 started_at = {NOW}, progress = 0, not_before = null, worker_id = "
            ))
            .push_bind(self.holder.as_str())
            .push(format!(", lease_until = {before}"))
            .push_bind(self.lease.as_str())
            .push(format!(
                "{after} where seq = (select seq from jobs where status = 'queued' \
                 and chunks is null and (not_before is null or not_before <= {NOW}) \
                 order by seq limit 1{SKIP_LOCKED}) and status = 'queued' \
                 returning seq, id, kind, run_seq, attempts, spec, worker_id, parent_seq, \
                 profile_digest"
            ));
        statements
            .then(
                "update runs set status = 'running' where seq = \
                 (select run_seq from jobs where status = 'running' and worker_id = ",
            )
            .push_bind(self.holder.as_str())
            .push(") returning id as claimed_run_id");
        // A chunk's sweep runs from its first claimed chunk (the chunk's row is locked
        // first, as every statement on both does).
        statements
            .then(&format!(
                "update jobs set started_at = coalesce(started_at, {NOW}), \
                 attempts = case when status = 'queued' then 1 else attempts end, \
                 status = case when status = 'queued' then 'running' else status end \
                 where seq = (select parent_seq from jobs where status = 'running' \
                 and worker_id = "
            ))
            .push_bind(self.holder.as_str())
            .push(") returning id as parent_id, spec as parent_spec, profile_digest as parent_profile");
    }

    /// The job claimed, from the rows the statements of a batch returned.
    pub(super) fn claimed(rows: &[DbRow]) -> Result<Option<ClaimedJob>, StoreError> {
        let Some(row) = returned_by(rows, "worker_id").next() else {
            return Ok(None);
        };
        let mut job = ClaimedJob::from_row(row)?;
        if let Some(row) = returned_by(rows, "claimed_run_id").next() {
            job.run_id = Some(row.try_get("claimed_run_id")?);
        }
        if let Some(row) = returned_by(rows, "parent_id").next() {
            job.parent = Some(ParentJob {
                id: row.try_get("parent_id")?,
                spec: row.try_get("parent_spec")?,
            });
            job.profile = row.try_get("parent_profile")?;
        }
        Ok(Some(job))
    }
}

impl Backend {
    pub async fn claim_next_job(
        &self,
        worker_id: &str,
        lease: Duration,
    ) -> Result<Option<ClaimedJob>, StoreError> {
        let claim = Claim::new(NextClaim { worker_id, lease });
        let mut statements = Statements::new();
        claim.push(&mut statements);
        let mut tx = self.write.begin().await?;
        let rows = statements.run(&mut tx).await?;
        tx.commit().await?;
        Claim::claimed(&rows)
    }

    pub async fn set_progress(
        &self,
        job: &ClaimedJob,
        progress: f64,
        lease: Duration,
    ) -> Result<bool, StoreError> {
        // A chunk whose sweep ended (cancelled, or failed by another chunk) stops too.
        let cancel: Option<bool> = query_scalar(&format!(
            "update jobs set progress = ?, lease_until = {NOW_PLUS} \
             where seq = ? and status = 'running' and attempts = ? and worker_id = ? \
             and (parent_seq is null \
               or parent_seq in (select seq from jobs where status = 'running')) \
             returning cancel_requested"
        ))
        .bind(progress.clamp(0.0, 1.0))
        .bind(plus(lease))
        .bind(job.seq)
        .bind(job.attempts)
        .bind(&job.worker_id)
        .fetch_optional(&mut *self.write.acquire().await?)
        .await?;
        // A job that is gone (its run deleted), no longer running, no longer this
        // worker's (its lease ran out) or part of a sweep that ended should stop too.
        Ok(cancel.unwrap_or(true))
    }

    pub async fn requeue_unfinished_jobs(
        &self,
        max_attempts: i64,
        at_start: bool,
    ) -> Result<(u64, u64), StoreError> {
        // At the start of a SQLite store every running job is a dead process's: the file
        // has one writing process, this one.
        let all = at_start && !SHARED;
        let mut tx = self.write.begin().await?;
        // A chunked sweep's parent holds no lease: its children do.
        let abandoned: Vec<Abandoned> = query_as(&format!(
            "select seq, attempts, run_seq, id, parent_seq from jobs where status = 'running' \
             and chunks is null and (? or lease_until is null or lease_until < {NOW}) \
             order by seq{SKIP_LOCKED}"
        ))
        .bind(all)
        .fetch_all(&mut *tx)
        .await?;
        let reason = format!("gave up after {max_attempts} attempts that did not finish");
        let (mut requeued, mut failed) = (0, 0);
        for (seq, attempts, run_seq, id, parent_seq) in abandoned {
            let fence = "where seq = ? and status = 'running' and attempts = ?";
            if attempts >= max_attempts {
                query(&format!(
                    "update jobs set status = 'failed', error = ?, finished_at = {NOW}, \
                     worker_id = null, lease_until = null {fence}"
                ))
                .bind(&reason)
                .bind(seq)
                .bind(attempts)
                .execute(&mut *tx)
                .await?;
                query(&format!(
                    "update runs set status = 'failed', error = ?, finished_at = {NOW} \
                     where seq = ?"
                ))
                .bind(&reason)
                .bind(run_seq)
                .execute(&mut *tx)
                .await?;
                notify(&mut tx, DONE_CHANNEL, id.as_str()).await?;
                if let Some(parent_seq) = parent_seq {
                    end_sweep(&mut tx, parent_seq, JobStatus::Failed, &reason).await?;
                }
                failed += 1;
            } else {
                query(&format!(
                    "update jobs set status = 'queued', progress = 0, started_at = null, \
                     worker_id = null, lease_until = null, not_before = {NOW_PLUS} {fence}"
                ))
                .bind(plus(backoff(attempts)))
                .bind(seq)
                .bind(attempts)
                .execute(&mut *tx)
                .await?;
                query("update runs set status = 'queued' where seq = ?")
                    .bind(run_seq)
                    .execute(&mut *tx)
                    .await?;
                notify(&mut tx, QUEUED_CHANNEL, "").await?;
                requeued += 1;
            }
        }
        tx.commit().await?;
        Ok((requeued, failed))
    }

    pub async fn finished_jobs(&self, ids: &[JobId]) -> Result<Vec<JobId>, StoreError> {
        if ids.is_empty() {
            return Ok(Vec::new());
        }
        let mut q = sqlx::QueryBuilder::<Db>::new(
            "select id from jobs where status in ('succeeded', 'failed', 'cancelled') and id in (",
        );
        let mut list = q.separated(", ");
        for id in ids {
            list.push_bind(id.as_str());
        }
        q.push(")");
        let done: Vec<String> = q.build_query_scalar().fetch_all(&self.read).await?;
        Ok(done.iter().map(|id| JobId::from_client(id)).collect())
    }

}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_backoff_doubles_from_two_seconds_to_a_minute() {
        let waits: Vec<u64> = (1..=8).map(|a| backoff(a).as_secs()).collect();
        assert_eq!(waits, [2, 4, 8, 16, 32, 60, 60, 60]);
    }
}
