//! `GET /healthz`: the database answers and the queue length.

use super::AppState;
use super::error::ApiResult;
use axum::Json;
use axum::extract::State;
use serde::Serialize;

#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Health {
    /// `ok` when the database answers.
    pub status: &'static str,
    pub version: &'static str,
    pub workers: usize,
    pub queued_jobs: i64,
}

/// Liveness and readiness.
#[utoipa::path(get, path = "/healthz", tag = "service",
    responses((status = 200, body = Health), (status = 503, description = "database unavailable")))]
pub async fn health(State(state): State<AppState>) -> ApiResult<Json<Health>> {
    let queued_jobs = state.service.queue_length().await?;
    Ok(Json(Health {
        status: "ok",
        version: env!("CARGO_PKG_VERSION"),
        workers: state.service.workers(),
        queued_jobs,
    }))
}
