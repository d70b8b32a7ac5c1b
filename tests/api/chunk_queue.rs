//! A chunked sweep's rows in the queue, on the selected backend (SQLite, or PostgreSQL
//! with `QUARTERCAR_TEST_BACKEND=postgres`), driven through the store as workers drive
//! it: the sweep is one job to clients, its progress counts its parts as far as each has
//! got, the last part queues the assembly exactly once (also when two last parts are stored at once), a
//! chunk whose lease ran out is retaken and stored once, a chunk failing after its last
//! attempt fails the sweep, and a cancel reaches every chunk.

use crate::queue::{SHORT, claim, expire, fresh_store};
use quartercar::store::{
    CancelOutcome, ClaimedJob, JobId, JobKind, JobStatus, NewJob, Owner, Store, StoreError,
    StudyFilter,
};
use std::time::Duration;

const ASSEMBLY: &str = r#"{"kind":"sweep_assembly"}"#;

/// A sweep of `n` chunks queued (the specs are opaque to the store).
async fn queue_sweep(store: &Store, n: usize) -> JobId {
    let id = JobId::new();
    let chunks: Vec<String> = (0..n)
        .map(|k| format!(r#"{{"kind":"sweep_chunk","from":{k},"to":{}}}"#, k + 1))
        .collect();
    store
        .insert_chunked_sweep(
            &NewJob::new(&id, r#"{"kind":"sweep"}"#, 10, &Owner::NONE),
            &chunks,
        )
        .await
        .expect("queue");
    id
}

/// A part of the table, as a chunk stores it.
fn part(k: usize) -> String {
    format!(r#"{{"k_s":[{k}]}}"#)
}

async fn progress(store: &Store, id: &JobId) -> (JobStatus, f64) {
    let job = store.get_job(id).await.expect("job");
    (job.status, job.progress)
}

async fn complete(store: &Store, chunk: &ClaimedJob) -> bool {
    let k: usize = chunk.spec[chunk.spec.find("from\":").expect("from") + 6..]
        .split(',')
        .next()
        .and_then(|n| n.parse().ok())
        .expect("a chunk");
    store
        .complete_chunk(chunk, &part(k), ASSEMBLY)
        .await
        .expect("store")
}

#[tokio::test]
async fn progress_counts_parts_and_two_last_parts_at_once_queue_one_assembly() {
    let (store, _dir) = fresh_store().await;
    let id = queue_sweep(&store, 3).await;
    // One sweep to clients: one queued job, one listed, no chunk found by id.
    assert_eq!(store.queued_jobs().await.expect("count"), 1);
    let filter = StudyFilter {
        limit: 10,
        ..StudyFilter::default()
    };
    let listed = store
        .list_studies(JobKind::Sweep, &filter)
        .await
        .expect("list");
    assert_eq!(listed.len(), 1);
    assert_eq!(listed[0].id, id);
    let chunk_id = JobId::from_client(&format!("{id}.0"));
    assert!(matches!(
        store.get_job(&chunk_id).await,
        Err(StoreError::NotFound)
    ));
    assert_eq!(progress(&store, &id).await, (JobStatus::Queued, 0.0));

    let first = claim(&store, "a/0").await;
    assert_eq!(first.parent.as_ref().map(|p| &p.id), Some(&id));
    assert_eq!(first.parent.as_ref().unwrap().spec, r#"{"kind":"sweep"}"#);
    assert_eq!(progress(&store, &id).await, (JobStatus::Running, 0.0));
    let second = claim(&store, "b/0").await;
    let third = claim(&store, "a/1").await;
    // Three chunks and the assembly: a quarter per part, a running chunk's own progress
    // counted as far as it has got.
    assert!(store.set_progress(&first, 0.5, SHORT).await.is_ok());
    assert_eq!(progress(&store, &id).await, (JobStatus::Running, 0.125));
    assert!(complete(&store, &first).await);
    assert_eq!(progress(&store, &id).await, (JobStatus::Running, 0.25));
    assert!(store.set_progress(&second, 0.4, SHORT).await.is_ok());
    assert_eq!(progress(&store, &id).await, (JobStatus::Running, 0.35));
    let (a, b) = tokio::join!(complete(&store, &second), complete(&store, &third));
    assert!(a && b);
    assert_eq!(progress(&store, &id).await, (JobStatus::Running, 0.75));

    let assembly = claim(&store, "b/1").await;
    assert_eq!(assembly.spec, ASSEMBLY);
    assert!(
        nothing_to_claim(&store).await,
        "one assembly, and the sweep itself is never claimed"
    );
    let parts = store.sweep_parts(&assembly).await.expect("parts");
    assert_eq!(parts, [part(0), part(1), part(2)], "in point order");
    assert!(
        store
            .complete_study(&assembly, r#"{"table":{"k_s":[0,1,2]}}"#, &[])
            .await
            .expect("store")
    );
    let job = store.get_job(&id).await.expect("job");
    assert_eq!((job.status, job.progress), (JobStatus::Succeeded, 1.0));
    assert_eq!(
        job.result,
        Some(serde_json::json!({"table": {"k_s": [0, 1, 2]}}))
    );
    assert!(
        !store
            .complete_study(&assembly, "{}", &[])
            .await
            .expect("fenced"),
        "stored once"
    );
    store.close().await;
}

#[tokio::test]
async fn a_chunk_whose_lease_ran_out_is_retaken_and_its_part_stored_once() {
    let (store, _dir) = fresh_store().await;
    let id = queue_sweep(&store, 2).await;
    let lost = claim(&store, "a/0").await;
    assert_eq!(expire(&store, 3).await, (1, 0));
    // The sweep keeps running: it holds no lease, its chunks do.
    assert_eq!(progress(&store, &id).await, (JobStatus::Running, 0.0));
    let other = claim_long(&store, "b/0").await;
    assert_ne!(other.spec, lost.spec);
    let retaken = claim(&store, "b/1").await;
    assert_eq!(retaken.spec, lost.spec);
    assert_eq!(retaken.attempts, 2);
    assert!(
        !complete(&store, &lost).await,
        "the lost lease stores nothing"
    );
    assert!(complete(&store, &retaken).await);
    assert!(!complete(&store, &retaken).await, "once");
    assert!(complete(&store, &other).await);
    let assembly = claim(&store, "c/0").await;
    assert_eq!(
        store.sweep_parts(&assembly).await.expect("parts"),
        [part(0), part(1)]
    );
    store.close().await;
}

#[tokio::test]
async fn a_chunk_failing_after_its_last_attempt_fails_the_sweep_and_ends_the_others() {
    let (store, _dir) = fresh_store().await;
    let id = queue_sweep(&store, 3).await;
    claim(&store, "a/0").await;
    let running = claim_long(&store, "b/0").await;
    assert_eq!(expire(&store, 1).await, (0, 1));
    let job = store.get_job(&id).await.expect("job");
    assert_eq!(job.status, JobStatus::Failed);
    assert!(
        job.error
            .as_deref()
            .is_some_and(|e| e.contains("1 attempts")),
        "{:?}",
        job.error
    );
    // The queued chunk is cancelled; the running one is told to stop and stores nothing.
    assert!(nothing_to_claim(&store).await);
    assert!(told_to_stop(&store, &running).await);
    assert!(!complete(&store, &running).await);
    store.close().await;
}

/// Whether no job is there to claim.
async fn nothing_to_claim(store: &Store) -> bool {
    let claimed = store.claim_next_job("z/0", SHORT).await.expect("claim");
    claimed.is_none()
}

/// Whether the heartbeat of `job` tells its worker to stop.
async fn told_to_stop(store: &Store, job: &ClaimedJob) -> bool {
    store.set_progress(job, 0.5, SHORT).await.expect("beat")
}

/// Claims the next job at once, leased far beyond the test.
async fn claim_long(store: &Store, worker: &str) -> ClaimedJob {
    store
        .claim_next_job(worker, Duration::from_secs(600))
        .await
        .expect("claim")
        .expect("a queued chunk")
}

#[tokio::test]
async fn a_failing_chunk_fails_its_sweep_with_its_reason() {
    let (store, _dir) = fresh_store().await;
    let id = queue_sweep(&store, 2).await;
    let chunk = claim(&store, "a/0").await;
    store
        .finish_job_unsuccessfully(&chunk, JobStatus::Failed, "budget_exceeded: steps")
        .await
        .expect("fail");
    let job = store.get_job(&id).await.expect("job");
    assert_eq!(job.status, JobStatus::Failed);
    assert_eq!(job.error.as_deref(), Some("budget_exceeded: steps"));
    assert!(nothing_to_claim(&store).await);
    store.close().await;
}

#[tokio::test]
async fn a_cancel_reaches_every_chunk_queued_or_running() {
    let (store, _dir) = fresh_store().await;
    let id = queue_sweep(&store, 3).await;
    let running = claim(&store, "a/0").await;
    assert_eq!(
        store.cancel_job(&id).await.expect("cancel"),
        CancelOutcome::Cancelled
    );
    let job = store.get_job(&id).await.expect("job");
    assert_eq!(job.status, JobStatus::Cancelled);
    assert!(nothing_to_claim(&store).await);
    assert!(told_to_stop(&store, &running).await);
    assert!(!complete(&store, &running).await, "its part counts no more");
    assert_eq!(
        store.cancel_job(&id).await.expect("again"),
        CancelOutcome::AlreadyFinished
    );
    assert!(matches!(
        store
            .cancel_job(&JobId::from_client(&format!("{id}.1")))
            .await,
        Err(StoreError::NotFound)
    ));
    store.close().await;
}
