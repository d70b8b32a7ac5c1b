//! `Idempotency-Key` on the routes that queue jobs, on the selected backend: a repeated
//! submission is answered with the job the first one queued (waited for like a new one),
//! concurrent repetitions queue one job, a key reused for another request or malformed is
//! refused with nothing stored, and keys are their caller's own.

use crate::access::class::{Caller, class_app, small_simulation};
use crate::helpers::{
    TestApp, assert_problem, harmonic_request, release_track, spawn_app, spawn_app_with,
};
use crate::sweeps::sweep;
use reqwest::Response;
use reqwest::header::HeaderValue;
use serde_json::{Value, json};

/// `POST path` as JSON with `Idempotency-Key: key`.
async fn send_keyed(app: &TestApp, path: &str, key: HeaderValue, body: &Value) -> Response {
    app.client
        .post(app.url(path))
        .header("idempotency-key", key)
        .json(body)
        .send()
        .await
        .expect("post")
}

/// `POST path` as JSON with `Idempotency-Key: key`: the status and body.
async fn post_keyed(app: &TestApp, path: &str, key: &str, body: &Value) -> (u16, Value) {
    let key = HeaderValue::from_str(key).expect("a header value");
    let response = send_keyed(app, path, key, body).await;
    let status = response.status().as_u16();
    (status, response.json().await.expect("json"))
}

#[tokio::test]
async fn a_repeated_simulation_is_answered_with_the_run_the_first_one_queued() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let body = small_simulation("retried");
    let (status, first) = post_keyed(&app, "/api/v1/simulations", "lab-7-run-1", &body).await;
    assert_eq!(status, 202, "{first}");
    for _ in 0..3 {
        let (status, again) = post_keyed(&app, "/api/v1/simulations", "lab-7-run-1", &body).await;
        assert_eq!(status, 202, "{again}");
        assert_eq!(again["id"], first["id"]);
        assert_eq!(again["status"], "queued");
    }
    // The same key in its structured-field form is the same key.
    let (_, quoted) = post_keyed(&app, "/api/v1/simulations", "\"lab-7-run-1\"", &body).await;
    assert_eq!(quoted["id"], first["id"]);
    assert_eq!(app.job_count().await, 1);
    assert_eq!(app.count("select count(*) from runs").await, 1);
    // Another key, or none, is another submission.
    let (_, other) = post_keyed(&app, "/api/v1/simulations", "lab-7-run-2", &body).await;
    assert_ne!(other["id"], first["id"]);
    let (status, _) = app.post_json("/api/v1/simulations", &body).await;
    assert_eq!(status, 202);
    assert_eq!(app.job_count().await, 3);
}

#[tokio::test]
async fn a_repetition_after_the_job_finished_answers_the_finished_run_at_once() {
    let app = spawn_app().await;
    let body = harmonic_request();
    let (status, first) =
        post_keyed(&app, "/api/v1/simulations?wait=30", "finished-once", &body).await;
    assert_eq!(status, 201, "{first}");
    let started = std::time::Instant::now();
    let (status, again) =
        post_keyed(&app, "/api/v1/simulations?wait=30", "finished-once", &body).await;
    assert_eq!(status, 201, "{again}");
    assert_eq!(again["id"], first["id"]);
    assert_eq!(again["status"], "succeeded");
    // Answered from the stored job, not at the end of the wait.
    assert!(
        started.elapsed().as_secs_f64() < 20.0,
        "{:?}",
        started.elapsed()
    );
    assert_eq!(app.job_count().await, 1);
}

#[tokio::test]
async fn concurrent_repetitions_queue_one_job_and_all_name_it() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let body = small_simulation("raced");
    let mut racing = tokio::task::JoinSet::new();
    for _ in 0..12 {
        let request = app
            .client
            .post(app.url("/api/v1/simulations"))
            .header("idempotency-key", "raced-key")
            .json(&body);
        racing.spawn(async move {
            let response = request.send().await.expect("post");
            let status = response.status().as_u16();
            (status, response.json::<Value>().await.expect("json"))
        });
    }
    let answers = racing.join_all().await;
    let first = &answers[0].1["id"];
    for (status, answer) in &answers {
        assert_eq!(*status, 202, "{answer}");
        assert_eq!(&answer["id"], first);
    }
    assert_eq!(app.job_count().await, 1);
}

#[tokio::test]
async fn sweeps_and_fits_take_keys_too() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let body = sweep(json!({"k_s": {"from": 100, "to": 300, "steps": 3}}));
    let (status, first) = post_keyed(&app, "/api/v1/sweeps", "sweep-1", &body).await;
    assert_eq!(status, 202, "{first}");
    let (_, again) = post_keyed(&app, "/api/v1/sweeps", "sweep-1", &body).await;
    assert_eq!(again["id"], first["id"]);

    let (t, z) = release_track(0.0, 0.7e-3, 1);
    let experiment = app.upload_track(&t, &z).await;
    let fit = json!({
        "experiment": experiment,
        "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 150, "c_s": 5, "k_t": 10000},
        "free": ["k_s", "c_s", "offset", "t0", "z0"]
    });
    let (status, first_fit) = post_keyed(&app, "/api/v1/fits", "fit-1", &fit).await;
    assert_eq!(status, 202, "{first_fit}");
    let (_, again) = post_keyed(&app, "/api/v1/fits", "fit-1", &fit).await;
    assert_eq!(again["id"], first_fit["id"]);
    assert_eq!(app.job_count().await, 2);
    // A key is one submission whatever the route: the sweep's key cannot queue a fit.
    let (status, reused) = post_keyed(&app, "/api/v1/fits", "sweep-1", &fit).await;
    assert_eq!(status, 422, "{reused}");
    assert_eq!(reused["code"], "idempotency_key_reused");
    assert_eq!(app.job_count().await, 2);
}

#[tokio::test]
async fn a_key_reused_for_another_request_or_malformed_is_refused_and_stores_nothing() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let (status, _) = post_keyed(
        &app,
        "/api/v1/simulations",
        "k1",
        &small_simulation("first"),
    )
    .await;
    assert_eq!(status, 202);
    let second = small_simulation("second");
    let response = send_keyed(
        &app,
        "/api/v1/simulations",
        HeaderValue::from_static("k1"),
        &second,
    )
    .await;
    let problem = assert_problem(response, 422, "idempotency_key_reused").await;
    assert_eq!(problem["parameter"], "Idempotency-Key");
    let too_long = "k".repeat(256);
    for key in ["", "two words", "caf\u{e9}", "\"half", too_long.as_str()] {
        let value = HeaderValue::from_bytes(key.as_bytes()).expect("a header value");
        let body = small_simulation("bad key");
        let response = send_keyed(&app, "/api/v1/simulations", value, &body).await;
        let problem = assert_problem(response, 422, "invalid_parameters").await;
        assert_eq!(problem["parameter"], "Idempotency-Key", "{key}: {problem}");
    }
    // Two keys, as a proxy joins repeated fields.
    let body = small_simulation("two keys");
    let response = send_keyed(
        &app,
        "/api/v1/simulations",
        HeaderValue::from_static("k2,k3"),
        &body,
    )
    .await;
    assert_problem(response, 422, "invalid_parameters").await;
    assert_eq!(app.job_count().await, 1);
}

#[tokio::test]
async fn keys_are_their_callers_own() {
    let (class, app) = class_app().await;
    let before = app.job_count().await;
    let mut ids = Vec::new();
    for caller in [
        Caller::StudentA,
        Caller::StudentB,
        Caller::BenchA,
        Caller::StudentA,
    ] {
        let answer: Value = class
            .request(&app, caller, reqwest::Method::POST, "/api/v1/simulations")
            .header("idempotency-key", "same-key")
            .json(&small_simulation("shared key"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        ids.push(answer["id"].as_str().expect("an id").to_string());
    }
    // Student A's repetition names their own run; the others queued theirs.
    assert_eq!(ids[3], ids[0]);
    assert!(
        ids[0] != ids[1] && ids[1] != ids[2] && ids[0] != ids[2],
        "{ids:?}"
    );
    assert_eq!(app.job_count().await, before + 3);
}

/// Uploads `bytes` raw with `query` under `Idempotency-Key: key`: the status and body.
async fn upload_keyed(app: &TestApp, query: &str, key: &str, bytes: &[u8]) -> (u16, Value) {
    let response = app
        .client
        .post(app.url(&format!("/api/v1/experiments?{query}")))
        .header("idempotency-key", key)
        .header("content-type", "text/plain")
        .body(bytes.to_vec())
        .send()
        .await
        .expect("post");
    let status = response.status().as_u16();
    (status, response.json().await.expect("json"))
}

#[tokio::test]
async fn a_repeated_upload_is_answered_with_the_run_the_first_one_stored_even_as_a_copy() {
    let app = spawn_app().await;
    let track = crate::helpers::fixture("sample_tracker_tab.txt");
    // A copy is asked for: without a key, every repetition would store one more run.
    let (status, first) = upload_keyed(&app, "copy=true&name=bench", "upload-1", &track).await;
    assert_eq!(status, 201, "{first}");
    for _ in 0..2 {
        let (status, again) = upload_keyed(&app, "copy=true&name=bench", "upload-1", &track).await;
        assert_eq!(status, 201, "{again}");
        assert_eq!(again["id"], first["id"]);
        assert_eq!(again["duplicate"], false);
    }
    assert_eq!(app.count("select count(*) from experiments").await, 1);
    // Another key is another upload.
    let (status, other) = upload_keyed(&app, "copy=true&name=bench", "upload-2", &track).await;
    assert_eq!(status, 201, "{other}");
    assert_ne!(other["id"], first["id"]);
    // The key with another file, or the same file said of differently, is refused and
    // stores nothing.
    let (t, z) = release_track(0.0, 0.7e-3, 3);
    let mut other_file = String::from("\tmass A\t\t\nt\tx\ty\t\n");
    for (t, z) in t.iter().zip(&z) {
        other_file.push_str(&format!("{t:.3}\t0.1\t{z:.6}\n"));
    }
    for (query, bytes) in [
        ("copy=true&name=bench", other_file.as_bytes()),
        ("copy=true&name=renamed", &track[..]),
    ] {
        let (status, refused) = upload_keyed(&app, query, "upload-1", bytes).await;
        assert_eq!(status, 422, "{refused}");
        assert_eq!(refused["code"], "idempotency_key_reused");
        assert_eq!(refused["parameter"], "Idempotency-Key");
    }
    let (status, bad) = upload_keyed(&app, "copy=true", "two words", &track).await;
    assert_eq!(status, 422, "{bad}");
    assert_eq!(bad["parameter"], "Idempotency-Key");
    assert_eq!(app.count("select count(*) from experiments").await, 2);
}

#[tokio::test]
async fn a_repeated_upload_is_answered_from_its_key_without_reading_the_file_again() {
    let app = spawn_app().await;
    let track = crate::helpers::fixture("sample_tracker_tab.txt");
    let (status, first) = upload_keyed(&app, "name=bench", "upload-1", &track).await;
    assert_eq!(status, 201, "{first}");
    let database = app.database.clone();
    let dir = app.stop().await;
    // The server comes back refusing files of more than ten rows, as this one is.
    let app =
        crate::helpers::start_app_at_database(dir, &database, |c| c.max_upload_rows = 10).await;
    let (status, again) = upload_keyed(&app, "name=bench", "upload-1", &track).await;
    assert_eq!(status, 201, "{again}");
    assert_eq!(again["id"], first["id"]);
    assert_eq!(again["analysis"], first["analysis"]);
    // Read again, the file is refused: the repetition was answered without reading it.
    let (status, read) = upload_keyed(&app, "name=bench", "upload-2", &track).await;
    assert_eq!(status, 413, "{read}");
    assert_eq!(app.count("select count(*) from experiments").await, 1);
}
