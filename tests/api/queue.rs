//! The queue's leases on the selected backend (SQLite, or PostgreSQL with
//! `QUARTERCAR_TEST_BACKEND=postgres`): a job whose worker stops renewing its lease is
//! queued again by anyone after a backoff, the worker that lost it can neither store a
//! result nor keep its progress, another worker finishes it exactly once, and a job whose
//! workers keep dying fails after its last attempt. On PostgreSQL, `?wait=` answers from
//! a process that runs no workers when another process finishes the job, with the
//! queue's notifications and without them (polling), and the queue's capacity holds for
//! every process at once.

use crate::helpers::{harmonic_request, poll_until, spawn_app_with};
use quartercar::store::{ClaimedJob, JobId, JobKind, JobStatus, NewJob, Owner, Store};
use std::time::Duration;

/// A fresh store of the selected backend, and the folder of its SQLite file.
pub async fn fresh_store() -> (Store, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("temp dir");
    let database = if crate::postgres::selected() {
        crate::postgres::fresh_database().await
    } else {
        dir.path().join("q.db").to_str().expect("utf-8").to_string()
    };
    (Store::open(&database).await.expect("open"), dir)
}

pub const SHORT: Duration = Duration::from_secs(1);

/// Claims the job as `worker`, waiting out a backoff (generously bounded).
pub async fn claim(store: &Store, worker: &str) -> ClaimedJob {
    poll_until(&format!("{worker} claims the job"), async || {
        store.claim_next_job(worker, SHORT).await.expect("claim")
    })
    .await
}

/// Queues again the job whose lease ran out, once it has (generously bounded).
pub async fn expire(store: &Store, max_attempts: i64) -> (u64, u64) {
    poll_until("the lease runs out", async || {
        let outcome = store
            .requeue_unfinished_jobs(max_attempts, false)
            .await
            .expect("requeue");
        (outcome != (0, 0)).then_some(outcome)
    })
    .await
}

#[tokio::test]
async fn waiters_find_finished_jobs_only_never_jobs_not_stored_yet() {
    let (store, _dir) = fresh_store().await;
    let (queued, done, unknown) = (JobId::new(), JobId::new(), JobId::new());
    for id in [&queued, &done] {
        store
            .insert_study(
                &NewJob::new(id, r#"{"kind":"sweep"}"#, 10, &Owner::NONE),
                JobKind::Sweep,
            )
            .await
            .expect("queue");
    }
    // The oldest is claimed first: `queued` runs, then stores its result.
    let running = claim(&store, "a/0").await;
    assert_eq!(running.id, queued);
    let ids = [queued.clone(), done.clone(), unknown.clone()];
    assert!(store.finished_jobs(&ids).await.expect("look up").is_empty());
    assert!(
        store
            .complete_study(&running, "{}", &[])
            .await
            .expect("store")
    );
    // A waiter registers before its job is stored: an id without a job is not finished.
    assert_eq!(store.finished_jobs(&ids).await.expect("look up"), [queued]);
    store.close().await;
}

#[tokio::test]
async fn a_lost_lease_is_taken_over_and_the_result_is_stored_once() {
    let (store, _dir) = fresh_store().await;
    let id = JobId::new();
    store
        .insert_study(
            &NewJob::new(&id, r#"{"kind":"sweep"}"#, 10, &Owner::NONE),
            JobKind::Sweep,
        )
        .await
        .expect("queue");

    let first = claim(&store, "a/0").await;
    assert_eq!(first.attempts, 1, "the attempt counts from the claim");
    assert_eq!(expire(&store, 3).await, (1, 0));
    let job = store.get_job(&id).await.expect("job");
    assert_eq!(job.status, JobStatus::Queued);

    // The worker that lost its lease is told to stop and stores nothing.
    assert!(
        store
            .set_progress(&first, 0.5, SHORT)
            .await
            .expect("progress")
    );
    assert!(
        !store
            .complete_study(&first, "{}", &[])
            .await
            .expect("fenced")
    );

    let second = claim(&store, "b/0").await;
    assert_eq!(second.attempts, 2);
    assert!(
        !store
            .complete_study(&first, "{}", &[])
            .await
            .expect("fenced")
    );
    assert!(
        !store
            .set_progress(&second, 0.5, SHORT)
            .await
            .expect("progress")
    );
    assert!(
        store
            .complete_study(&second, r#"{"n":1}"#, &[])
            .await
            .expect("store")
    );
    assert!(
        !store
            .complete_study(&second, r#"{"n":2}"#, &[])
            .await
            .expect("once")
    );
    let job = store.get_job(&id).await.expect("job");
    assert_eq!(job.status, JobStatus::Succeeded);
    assert_eq!(job.result, Some(serde_json::json!({"n": 1})));
    assert_eq!(job.attempts, 2);
    store.close().await;
}

#[tokio::test]
async fn a_job_whose_workers_keep_dying_fails_after_its_last_attempt() {
    let (store, _dir) = fresh_store().await;
    let id = JobId::new();
    store
        .insert_study(
            &NewJob::new(&id, r#"{"kind":"sweep"}"#, 10, &Owner::NONE),
            JobKind::Sweep,
        )
        .await
        .expect("queue");
    claim(&store, "a/0").await;
    assert_eq!(expire(&store, 2).await, (1, 0));
    let second = claim(&store, "b/0").await;
    assert_eq!(second.attempts, 2);
    assert_eq!(expire(&store, 2).await, (0, 1));
    let job = store.get_job(&id).await.expect("job");
    assert_eq!(job.status, JobStatus::Failed);
    assert!(
        job.error
            .as_deref()
            .is_some_and(|e| e.contains("2 attempts")),
        "{:?}",
        job.error
    );
    assert!(
        store
            .claim_next_job("c/0", SHORT)
            .await
            .expect("claim")
            .is_none()
    );
    store.close().await;
}

/// `?wait=` on an API process without workers, the job run by another process; both
/// hear the queue's notifications when `listen`, else they poll.
async fn wait_across_processes(listen: bool) {
    let api = spawn_app_with(|c| {
        c.workers = 0;
        c.store.listen = listen;
    })
    .await;
    let database = api.database.clone();
    let worker = spawn_app_with(|c| {
        c.database = database;
        c.workers = 1;
        c.store.listen = listen;
    })
    .await;
    let (status, run) = api
        .post_json("/api/v1/simulations?wait=60", &harmonic_request())
        .await;
    assert_eq!(status, 201, "{run}");
    assert_eq!(run["status"], "succeeded", "{run}");
    worker.stop().await;
    api.stop().await;
}

#[tokio::test]
async fn wait_answers_from_a_process_without_workers_when_another_finishes_the_job() {
    if !crate::postgres::selected() {
        println!(
            "skipped: needs QUARTERCAR_TEST_BACKEND=postgres (one SQLite file has one process)"
        );
        return;
    }
    wait_across_processes(true).await;
}

#[tokio::test]
async fn without_notifications_workers_and_waiters_poll_and_still_answer() {
    if !crate::postgres::selected() {
        println!(
            "skipped: needs QUARTERCAR_TEST_BACKEND=postgres (notifications are PostgreSQL's)"
        );
        return;
    }
    wait_across_processes(false).await;
}

#[tokio::test]
async fn the_queue_capacity_holds_for_submissions_racing_through_two_processes() {
    if !crate::postgres::selected() {
        println!(
            "skipped: needs QUARTERCAR_TEST_BACKEND=postgres (one SQLite file has one process)"
        );
        return;
    }
    const CAPACITY: usize = 5;
    let first = spawn_app_with(|c| {
        c.workers = 0;
        c.queue_capacity = CAPACITY;
    })
    .await;
    let database = first.database.clone();
    let second = spawn_app_with(|c| {
        c.database = database;
        c.workers = 0;
        c.queue_capacity = CAPACITY;
    })
    .await;
    // No worker takes anything: exactly the capacity is accepted, however the 40
    // submissions interleave across the two processes and their connections.
    let request = harmonic_request();
    let answers = futures_util::future::join_all((0..40).map(|i| {
        let app = if i % 2 == 0 { &first } else { &second };
        app.post_json("/api/v1/simulations", &request)
    }))
    .await;
    let accepted = answers.iter().filter(|(status, _)| *status == 202).count();
    for (status, body) in answers.iter().filter(|(status, _)| *status != 202) {
        assert_eq!(
            (*status, body["code"].as_str()),
            (429, Some("queue_full")),
            "{body}"
        );
    }
    assert_eq!(accepted, CAPACITY);
    let (status, runs) = first.get_json("/api/v1/runs?limit=100").await;
    assert_eq!(status, 200);
    assert_eq!(
        runs["runs"].as_array().map(Vec::len),
        Some(CAPACITY),
        "{runs}"
    );
    second.stop().await;
    first.stop().await;
}

#[tokio::test]
async fn a_wait_is_answered_when_the_lease_checker_fails_its_job() {
    // No workers of its own: a worker elsewhere claims the job and dies with it, on its
    // only attempt, and this process's lease checker fails it.
    let app = spawn_app_with(|c| {
        c.workers = 0;
        c.lease = SHORT;
        c.max_attempts = 1;
    })
    .await;
    let (client, url) = (app.client.clone(), app.url("/api/v1/simulations?wait=60"));
    let started = std::time::Instant::now();
    let submission = tokio::spawn(async move {
        let r = client.post(url).json(&harmonic_request()).send().await;
        let r = r.expect("the server answers");
        let status = r.status().as_u16();
        (status, r.json::<serde_json::Value>().await.expect("JSON"))
    });
    // Once the job is queued (its run is listed), the other worker takes it.
    poll_until("the run to be listed", async || {
        let (_, page) = app.get_json("/api/v1/runs").await;
        (page["runs"].as_array().is_some_and(|r| !r.is_empty())).then_some(())
    })
    .await;
    let ghost = Store::open(&app.database).await.expect("open");
    let claimed = ghost.claim_next_job("ghost/0", SHORT).await.expect("claim");
    assert!(claimed.is_some(), "the queued job was not there to claim");
    let (status, run) = submission.await.expect("the submission");
    let waited = started.elapsed();
    assert_eq!(
        (status, &run["status"]),
        (201, &serde_json::json!("failed")),
        "{run}"
    );
    // The checker fails it within a few leases; the wait ends then, not at its timeout.
    assert!(
        waited < Duration::from_secs(40),
        "answered after {waited:?}"
    );
    ghost.close().await;
    app.stop().await;
}

/// A queued simulation of the Table 1 bench released by the body (2 s at 100 Hz).
fn release_simulation() -> quartercar::model::spec::Simulation {
    use quartercar::model::excitation::{Excitation, Lift, Release};
    use quartercar::model::params::Params;
    use quartercar::model::spec::{RunMeta, SimSpec, Simulation};
    use quartercar::model::terms::Terms;
    let excitation = Excitation::Release(Release {
        from_height_m: None,
        rest_height_m: None,
        displacement_m: Some(0.05),
        lift: Lift::Body,
    });
    let initial = excitation
        .initial_state(&Params::TABLE1)
        .expect("initial state");
    Simulation {
        meta: RunMeta {
            name: "release".into(),
            tags: Default::default(),
            notes: None,
        },
        spec: SimSpec {
            params: Params::TABLE1,
            excitation,
            initial,
            duration_s: 2.0,
            sample_rate_hz: 100.0,
            n_samples: 201,
        },
        initial_input: None,
        terms: Terms::NONE,
    }
}

/// The text of a run's stored analysis document.
fn analysis_text(run: &quartercar::store::StoredRun) -> String {
    let analysis = run.analysis.as_ref().expect("an analysis");
    analysis.document().expect("a document").get().to_string()
}

#[tokio::test]
async fn a_simulation_is_stored_only_by_the_worker_holding_it_and_its_store_claims_the_next() {
    use quartercar::store::{NextClaim, RunStatus};
    let (store, _dir) = fresh_store().await;
    let sim = release_simulation();
    let queue = |id| NewJob::new(id, r#"{"kind":"simulation"}"#, 10, &Owner::NONE);
    let (first, second) = (JobId::new(), JobId::new());
    let run = store
        .insert_simulation(&queue(&first), &sim)
        .await
        .expect("queue");

    let stale = claim(&store, "a/0").await;
    assert_eq!(stale.id, first);
    assert_eq!(expire(&store, 3).await, (1, 0));
    let holder = claim(&store, "b/0").await;
    assert_eq!((holder.id.clone(), holder.attempts), (first.clone(), 2));
    store
        .insert_simulation(&queue(&second), &sim)
        .await
        .expect("queue");

    let z: Vec<f64> = (0..201).map(|k| f64::from(k) * 1e-4).collect();
    let channels: Vec<(&str, &[f64])> = ["z_u", "v_u", "z_s", "v_s"]
        .into_iter()
        .map(|name| (name, z.as_slice()))
        .collect();
    let analysis = serde_json::json!({"stored_by": "a"});
    let next = NextClaim {
        worker_id: "a/0",
        lease: Duration::from_secs(600),
    };
    // The worker that lost the job stores nothing, and is given the next job all the same.
    let claimed = store
        .complete_simulation(&stale, &channels, &analysis, 201, Some(next))
        .await
        .expect("fenced");
    let claimed = claimed.expect("the next job is claimed with the outcome");
    assert_eq!((claimed.id.clone(), claimed.attempts), (second.clone(), 1));
    assert!(claimed.run_id.is_some(), "the claimed job names its run");
    let (job, stored) = (
        store.get_job(&first).await.expect("job"),
        store.get_run(&run).await.expect("run"),
    );
    assert_eq!(
        (job.status, stored.status),
        (JobStatus::Running, RunStatus::Running)
    );
    assert!(
        stored.analysis.is_none(),
        "no analysis from the stale worker"
    );

    // The worker holding it stores it: samples (which the stale worker would have made
    // conflict had it inserted them), analysis and status; once, and nothing is claimed
    // without asking.
    let analysis = serde_json::json!({"stored_by": "b"});
    let none = store
        .complete_simulation(&holder, &channels, &analysis, 201, None)
        .await
        .expect("stored");
    assert!(none.is_none());
    let (job, stored) = (
        store.get_job(&first).await.expect("job"),
        store.get_run(&run).await.expect("run"),
    );
    assert_eq!(
        (job.status, stored.status),
        (JobStatus::Succeeded, RunStatus::Succeeded)
    );
    assert_eq!(stored.n_samples(), 201);
    let text = analysis_text(&stored);
    assert!(text.contains(r#""stored_by":"b""#), "{text}");
    let again = store
        .complete_simulation(&holder, &channels, &serde_json::json!({}), 201, None)
        .await;
    assert!(
        again.is_ok(),
        "a repeated outcome changes nothing: {again:?}"
    );
    let text = analysis_text(&store.get_run(&run).await.expect("run"));
    assert!(text.contains(r#""stored_by":"b""#), "{text}");
    store.close().await;
}
