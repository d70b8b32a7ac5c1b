//! The job queue: back-pressure, cancellation, and failures that leave the pool alive.

use crate::helpers::{assert_problem, harmonic_request, spawn_app_with};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_answers_429_with_retry_after_and_stores_nothing_more() {
    let app = spawn_app_with(|c| {
        c.workers = 0;
        c.queue_capacity = 2;
    })
    .await;
    for _ in 0..2 {
        let (status, _) = app
            .post_json("/api/v1/simulations", &harmonic_request())
            .await;
        assert_eq!(status, 202);
    }
    let r = app
        .client
        .post(app.url("/api/v1/simulations"))
        .json(&harmonic_request())
        .send()
        .await
        .unwrap();
    let retry_after: u64 = r.headers()["retry-after"]
        .to_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(retry_after >= 1);
    assert_problem(r, 429, "queue_full").await;
    assert_eq!(app.runs().await.len(), 2);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_queued_job_is_cancelled_at_once_and_cannot_be_cancelled_twice() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let (_, run) = app
        .post_json("/api/v1/simulations", &harmonic_request())
        .await;
    let job = run["links"]["job"].as_str().unwrap().to_string();
    let (status, cancelled) = app.delete(&job).await;
    assert_eq!(status, 200);
    assert_eq!(cancelled["status"], "cancelled");
    let (_, run) = app.get_json(run["links"]["self"].as_str().unwrap()).await;
    assert_eq!(run["status"], "cancelled");
    let r = app.client.delete(app.url(&job)).send().await.unwrap();
    assert_problem(r, 409, "job_finished").await;
    let r = app
        .get(&format!(
            "{}/samples",
            run["links"]["self"].as_str().unwrap()
        ))
        .await;
    assert_problem(r, 409, "not_ready").await;
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_running_job_stops_when_cancelled() {
    let app = spawn_app_with(|c| c.workers = 1).await;
    // The longest run allowed: 2 000 000 samples takes long enough to be caught running.
    let mut request = harmonic_request();
    request["duration_s"] = serde_json::json!(1999.9);
    let mut runs = Vec::new();
    for _ in 0..3 {
        let (_, run) = app.post_json("/api/v1/simulations", &request).await;
        runs.push(run);
    }
    // Cancel every job; whichever is running gets the request, the queued ones end at once.
    for run in &runs {
        let (status, _) = app.delete(run["links"]["job"].as_str().unwrap()).await;
        assert!(status == 200 || status == 202 || status == 409, "{status}");
    }
    let mut cancelled = 0;
    for run in &runs {
        let done = app.follow(run["links"]["self"].as_str().unwrap()).await;
        if done["status"] == "cancelled" {
            cancelled += 1;
        }
    }
    assert!(cancelled >= 2, "{cancelled} of 3 cancelled");
    // The pool is still alive afterwards.
    let run = app
        .submit_and_follow("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(run["status"], "succeeded", "{run}");
    app.stop().await;
}

#[tokio::test]
async fn a_full_queue_refuses_sweeps_whole_and_in_chunks_and_stores_none() {
    // 1 s at 1 kHz is 1,001 samples a point: 1,500 samples of work a chunk puts each of
    // the 4 points of the second sweep in a chunk of its own.
    let app = spawn_app_with(|c| {
        c.workers = 0;
        c.queue_capacity = 1;
        c.sweep_chunk_work = 1_500;
    })
    .await;
    let sweep = |name: &str, steps: u32| {
        serde_json::json!({
            "base": {
                "name": name,
                "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
                "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
                "duration_s": 1,
                "sample_rate_hz": 1000
            },
            "vary": {"k_s": {"from": 100, "to": 400, "steps": steps}}
        })
    };
    let (status, first) = app.post_json("/api/v1/sweeps", &sweep("first", 1)).await;
    assert_eq!(status, 202, "{first}");
    for (name, steps) in [("whole", 1), ("in chunks", 4)] {
        let r = app
            .client
            .post(app.url("/api/v1/sweeps"))
            .json(&sweep(name, steps))
            .send()
            .await
            .unwrap();
        assert_problem(r, 429, "queue_full").await;
    }
    let (status, list) = app.get_json("/api/v1/sweeps").await;
    assert_eq!(status, 200);
    let ids: Vec<&str> = list["studies"]
        .as_array()
        .expect("studies")
        .iter()
        .filter_map(|s| s["id"].as_str())
        .collect();
    assert_eq!(ids, [first["id"].as_str().expect("id")], "{list}");
    app.stop().await;
}
