//! The queries of chunked sweeps (see [`crate::store::jobs`]): queuing a sweep as its
//! parent and chunks, storing a chunk's part of the table (and, with the last part,
//! queuing the assembly), reading the parts back, and ending a parent with its children.
//! Compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::dialect::*;
use super::jobs::{insert_study_row, study_profile};
use super::owner::OWNER_COLUMNS;
use crate::store::ids::JobId;
use crate::store::jobs::{ClaimedJob, NewJob};
use crate::store::kinds::{JobKind, JobStatus};
use crate::store::{DONE_CHANNEL, QUEUED_CHANNEL, StoreError};

/// The reason stored on a child whose sweep ended (cancelled or failed) before it did.
const SWEEP_ENDED: &str = "its sweep ended before this part";

/// Ends the running child `job` of a sweep that has ended meanwhile: it stores nothing.
pub(super) async fn end_orphan(tx: &mut DbConnection, job: &ClaimedJob) -> Result<(), StoreError> {
    query(&format!(
        "update jobs set status = 'cancelled', error = ?, result = null, finished_at = {NOW} \
         where seq = ?"
    ))
    .bind(SWEEP_ENDED)
    .bind(job.seq)
    .execute(&mut *tx)
    .await?;
    Ok(())
}

/// Ends the sweep `parent_seq` with `status` and `reason` unless it has already ended:
/// its queued children are cancelled (a running one stops at its next heartbeat, see
/// [`Backend::set_progress`]) and its waiters are told. The children are changed before
/// the parent, the order every statement keeps (see [`crate::store::jobs`]).
pub(super) async fn end_sweep(
    tx: &mut DbConnection,
    parent_seq: i64,
    status: JobStatus,
    reason: &str,
) -> Result<(), StoreError> {
    query(&format!(
        "update jobs set status = 'cancelled', error = ?, finished_at = {NOW} \
         where parent_seq = ? and status = 'queued'"
    ))
    .bind(SWEEP_ENDED)
    .bind(parent_seq)
    .execute(&mut *tx)
    .await?;
    let ended: Option<JobId> = query_scalar(&format!(
        "update jobs set status = ?, error = ?, finished_at = {NOW} \
         where seq = ? and status in ('queued', 'running') returning id"
    ))
    .bind(status)
    .bind(reason)
    .bind(parent_seq)
    .fetch_optional(&mut *tx)
    .await?;
    if let Some(id) = ended {
        notify(tx, DONE_CHANNEL, id.as_str()).await?;
    }
    Ok(())
}

impl Backend {
    pub async fn insert_chunked_sweep(
        &self,
        job: &NewJob<'_>,
        chunks: &[String],
    ) -> Result<(), StoreError> {
        let profile = study_profile(job).await?;
        let mut tx = self.write.begin().await?;
        let parent_seq = insert_study_row(
            &mut tx,
            job,
            (JobKind::Sweep, Some(chunks.len())),
            profile.as_ref(),
        )
        .await?;
        for (k, chunk) in chunks.iter().enumerate() {
            insert_child(&mut tx, parent_seq, &format!("{}.{k}", job.id), chunk, Some(k)).await?;
        }
        notify(&mut tx, QUEUED_CHANNEL, "").await?;
        tx.commit().await.map_err(crate::store::unconfirmed)?;
        Ok(())
    }

    pub async fn complete_chunk(
        &self,
        job: &ClaimedJob,
        part_json: &str,
        assembly_spec: &str,
    ) -> Result<bool, StoreError> {
        let parent_seq = job
            .parent_seq
            .ok_or_else(|| StoreError::Corrupt(format!("job {} is no chunk", job.id)))?;
        let mut tx = self.write.begin().await?;
        let done = query(&format!(
            "update jobs set status = 'succeeded', progress = 1, finished_at = {NOW}, result = ? \
             where seq = ? and status = 'running' and attempts = ? and worker_id = ?"
        ))
        .bind(part_json)
        .bind(job.seq)
        .bind(job.attempts)
        .bind(&job.worker_id)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() == 0 {
            return Ok(false);
        }
        // Under the parent's row lock: of two last parts stored at once, the second sees
        // the first's count.
        let counted: Option<(i64, i64, JobId)> = query_as(
            "update jobs set chunks_done = chunks_done + 1, \
             progress = (chunks_done + 1) * 1.0 / (chunks + 1) \
             where seq = ? and status = 'running' returning chunks_done, chunks, id",
        )
        .bind(parent_seq)
        .fetch_optional(&mut *tx)
        .await?;
        let counts = counted.is_some();
        match counted {
            None => end_orphan(&mut tx, job).await?,
            Some((done, chunks, parent_id)) if done == chunks => {
                let id = format!("{parent_id}.assembly");
                insert_child(&mut tx, parent_seq, &id, assembly_spec, None).await?;
                notify(&mut tx, QUEUED_CHANNEL, "").await?;
            }
            Some(_) => {}
        }
        tx.commit().await?;
        Ok(counts)
    }

    pub async fn sweep_parts(&self, job: &ClaimedJob) -> Result<Vec<String>, StoreError> {
        let parts: Vec<Option<String>> = query_scalar(
            "select result from jobs where parent_seq = ? and chunk is not null order by chunk",
        )
        .bind(job.parent_seq)
        .fetch_all(&self.read)
        .await?;
        parts
            .into_iter()
            .collect::<Option<Vec<String>>>()
            .filter(|p| !p.is_empty())
            .ok_or_else(|| StoreError::Corrupt(format!("a part of job {} is missing", job.id)))
    }
}

/// Queues a child of sweep `parent_seq` (a chunk at place `chunk`, or the assembly), owned
/// as its parent is.
async fn insert_child(
    tx: &mut DbConnection,
    parent_seq: i64,
    id: &str,
    spec_json: &str,
    chunk: Option<usize>,
) -> Result<(), StoreError> {
    query(&format!(
        "insert into jobs (id, kind, status, spec, parent_seq, chunk, created_at, \
         {OWNER_COLUMNS}) select ?, kind, 'queued', ?, seq, ?, {NOW}, {OWNER_COLUMNS} \
         from jobs where seq = ?"
    ))
    .bind(id)
    .bind(spec_json)
    .bind(chunk.map(|k| k as i64))
    .bind(parent_seq)
    .execute(&mut *tx)
    .await?;
    Ok(())
}
