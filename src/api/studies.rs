//! What fits and sweeps share: a queued job with a JSON result, its view, submission with
//! an optional wait, and reading it back by id.

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::runs::not_found;
use crate::store::jobs::JobRow;
use axum::Json;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::time::Duration;

/// A fit or sweep: its job's status and progress and, once succeeded, its result.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct StudyView {
    pub id: String,
    /// `fit` or `sweep`.
    pub kind: String,
    /// `queued | running | succeeded | failed | cancelled`.
    pub status: String,
    /// Fraction done, 0–1.
    pub progress: f64,
    pub error: Option<String>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// The outcome, once succeeded.
    #[schema(value_type = Option<Object>)]
    pub result: Option<Value>,
    pub links: BTreeMap<&'static str, String>,
}

/// Path of a study under `/api/v1`: `fits` or `sweeps`.
fn collection(kind: &str) -> &'static str {
    if kind == "fit" { "fits" } else { "sweeps" }
}

impl StudyView {
    /// The view of a study's job row.
    ///
    /// # Errors
    /// `internal` when the stored result is not JSON.
    pub fn from_row(j: JobRow) -> ApiResult<Self> {
        let result = j
            .result
            .as_deref()
            .map(serde_json::from_str::<Value>)
            .transpose()
            .map_err(|_| ApiError::internal())?;
        let mut links = BTreeMap::from([
            ("self", format!("/api/v1/{}/{}", collection(&j.kind), j.id)),
            ("job", format!("/api/v1/jobs/{}", j.id)),
        ]);
        if let Some(run) = result
            .as_ref()
            .and_then(|r| r.get("fitted_run"))
            .and_then(Value::as_str)
        {
            links.insert("fitted_run", format!("/api/v1/runs/{run}"));
        }
        if j.kind == "sweep" {
            links.insert("csv", format!("/api/v1/sweeps/{}?format=csv", j.id));
        }
        Ok(Self {
            id: j.id,
            kind: j.kind,
            status: j.status,
            progress: j.progress,
            error: j.error,
            created_at: j.created_at,
            started_at: j.started_at,
            finished_at: j.finished_at,
            result,
            links,
        })
    }
}

fn is_final(status: &str) -> bool {
    matches!(status, "succeeded" | "failed" | "cancelled")
}

/// Queues a validated study and answers 202 with its view, or 201 when it finished within
/// `wait` seconds.
///
/// # Errors
/// `queue_full` and storage errors.
pub async fn submit(
    state: &AppState,
    kind: &str,
    spec_json: &str,
    wait: Option<f64>,
) -> ApiResult<Response> {
    let (id, mut waiter) = state
        .pool
        .submit_study(kind, spec_json, wait.is_some())
        .await?;
    let finished = match wait {
        Some(w) => {
            let store = state.store.clone();
            let id = id.clone();
            waiter
                .wait(Duration::from_secs_f64(w), move || {
                    let (store, id) = (store.clone(), id.clone());
                    async move { store.get_job(&id).await.is_ok_and(|j| is_final(&j.status)) }
                })
                .await
        }
        None => false,
    };
    let view = StudyView::from_row(state.store.get_job(&id).await?)?;
    let status = if finished {
        StatusCode::CREATED
    } else {
        StatusCode::ACCEPTED
    };
    let location = view.links.get("self").cloned().unwrap_or_default();
    let mut response = (status, Json(view)).into_response();
    if let Ok(location) = HeaderValue::from_str(&location) {
        response.headers_mut().insert(header::LOCATION, location);
    }
    Ok(response)
}

/// A study of `kind` by its id; 404 for another kind or none.
///
/// # Errors
/// `not_found`; storage errors.
pub async fn get(state: &AppState, kind: &str, id: &str) -> ApiResult<JobRow> {
    let what = if kind == "fit" { "fit" } else { "sweep" };
    let job = state.store.get_job(id).await.map_err(not_found(what))?;
    if job.kind == kind {
        Ok(job)
    } else {
        Err(ApiError::not_found(what))
    }
}
