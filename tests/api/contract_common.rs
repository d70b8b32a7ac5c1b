//! What the contract tests add to the shared helpers: a request with any Content-Type or
//! none, the rows a refused request must not have stored, and a problem's exact pointer.

use crate::helpers::TestApp;
use serde_json::Value;

/// Posts `body` as it is, with `content_type` when given (no Content-Type otherwise).
pub async fn post_as(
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
    let r = post_as(app, path, Some("application/json"), body).await;
    let status = r.status().as_u16();
    (status, r.json().await.unwrap_or(Value::Null))
}

/// The runs listed and the jobs of every kind in the database.
pub async fn stored(app: &TestApp) -> (usize, i64) {
    (app.runs().await.len(), app.job_count().await)
}

/// Asserts a 422 `invalid_parameters` whose (first) `pointer` is exactly `pointer`.
pub fn assert_pointer(status: u16, body: &Value, pointer: &str) {
    assert_eq!(status, 422, "{body}");
    assert_eq!(body["code"], "invalid_parameters", "{body}");
    assert_eq!(body["pointer"], pointer, "{body}");
}
