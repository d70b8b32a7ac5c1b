//! What the contract tests share: raw requests, counts of stored rows, and a synthetic
//! release track uploaded as an experiment.

use crate::helpers::TestApp;
use serde_json::Value;

/// Posts `body` as it is, with `content_type` when given (none at all otherwise).
pub async fn post_raw(
    app: &TestApp,
    path: &str,
    content_type: Option<&str>,
    body: &str,
) -> reqwest::Response {
    let mut request = app.client.post(app.url(path)).body(body.to_string());
    if let Some(ct) = content_type {
        request = request.header("content-type", ct);
    }
    request.send().await.expect("request")
}

/// Posts `body` as it is, as `application/json`: the status and the answer.
pub async fn post_text(app: &TestApp, path: &str, body: &str) -> (u16, Value) {
    let r = post_raw(app, path, Some("application/json"), body).await;
    let status = r.status().as_u16();
    (status, r.json().await.unwrap_or(Value::Null))
}

/// Rows in the `runs` and `jobs` tables of the app's database.
pub async fn stored(app: &TestApp) -> (i64, i64) {
    let options = quartercar::store::connect_options(app.db_path.to_str().unwrap()).unwrap();
    let pool = sqlx::SqlitePool::connect_with(options).await.expect("db");
    let runs = sqlx::query_scalar("select count(*) from runs")
        .fetch_one(&pool)
        .await
        .expect("count runs");
    let jobs = sqlx::query_scalar("select count(*) from jobs")
        .fetch_one(&pool)
        .await
        .expect("count jobs");
    pool.close().await;
    (runs, jobs)
}

/// Asserts a 422 `invalid_parameters` whose `pointer` is `pointer`.
pub fn assert_pointer(status: u16, body: &Value, pointer: &str) {
    assert_eq!(status, 422, "{body}");
    assert_eq!(body["code"], "invalid_parameters", "{body}");
    assert_eq!(body["pointer"], pointer, "{body}");
}

/// Polls `path` (a run, fit or sweep) until its status is final.
pub async fn follow(app: &TestApp, path: &str) -> Value {
    for _ in 0..2400 {
        let (_, doc) = app.get_json(path).await;
        if matches!(
            doc["status"].as_str(),
            Some("succeeded" | "failed" | "cancelled")
        ) {
            return doc;
        }
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    }
    panic!("{path} did not finish");
}

/// Uploads a Tracker table of `z_s` (mass A: `t`, `x`, `y`) and returns the run id.
pub async fn upload_track(app: &TestApp, t: &[f64], z_s: &[f64]) -> String {
    let mut text = String::from("\tmass A\t\t\nt\tx\ty\t\n");
    for (t, z) in t.iter().zip(z_s) {
        text.push_str(&format!("{t:.4}\t0.1\t{z:.6}\n"));
    }
    let r = post_raw(app, "/api/v1/experiments", Some("text/plain"), &text).await;
    let status = r.status().as_u16();
    let body: Value = r.json().await.unwrap_or(Value::Null);
    assert!(status == 201 || status == 200, "upload: {status} {body}");
    body["id"].as_str().expect("run id").to_string()
}
