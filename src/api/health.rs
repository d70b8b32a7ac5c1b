//! `GET /healthz` (the database answers, the queue length, whether writes find the
//! storage full) and `GET /readyz` (fails while they do), and the watch of write
//! outcomes behind both.

use super::AppState;
use super::error::{ApiError, ApiResult};
use axum::Json;
use axum::extract::{Request, State};
use axum::http::StatusCode;
use axum::middleware::Next;
use axum::response::Response;
use serde::Serialize;

#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Health {
    /// `ok` when the database answers and takes writes, `degraded` while writes find the
    /// storage full.
    pub status: &'static str,
    /// `ok`, or `full` while writes are refused for a full disk.
    pub storage: &'static str,
    pub version: &'static str,
    pub workers: usize,
    pub queued_jobs: i64,
}

/// Liveness: the process and its database answer (`degraded` while the disk is full).
#[utoipa::path(get, path = "/healthz", tag = "service",
    responses((status = 200, body = Health), (status = 503, description = "database unavailable")))]
pub async fn health(State(state): State<AppState>) -> ApiResult<Json<Health>> {
    let queued_jobs = state.service.queue_length().await?;
    let full = state.service.storage_full().await;
    Ok(Json(Health {
        status: if full { "degraded" } else { "ok" },
        storage: if full { "full" } else { "ok" },
        version: env!("CARGO_PKG_VERSION"),
        workers: state.service.workers(),
        queued_jobs,
    }))
}

/// Readiness: the database answers and takes writes.
#[utoipa::path(get, path = "/readyz", tag = "service",
    responses((status = 200, body = Health),
        (status = 503, description = "database unavailable, or its disk full (`storage_full`)")))]
pub async fn ready(State(state): State<AppState>) -> ApiResult<Json<Health>> {
    let Json(health) = health(State(state)).await?;
    if health.storage == "full" {
        return Err(not_ready_while_full());
    }
    Ok(Json(health))
}

/// `503 storage_full` of `/readyz` while writes find the disk full.
#[must_use]
pub fn not_ready_while_full() -> ApiError {
    ApiError::storage_full(
        StatusCode::SERVICE_UNAVAILABLE,
        "the server's disk is full: writes are refused until space is freed",
    )
}

/// Records the outcome of every request that writes: a 507 marks the storage full, a
/// success marks it writable again.
pub async fn watch_storage(
    State(state): State<AppState>,
    request: Request,
    next: Next,
) -> Response {
    let writes = super::rules::changes_state(request.method());
    let response = next.run(request).await;
    if writes {
        let status = response.status();
        if status == StatusCode::INSUFFICIENT_STORAGE {
            state.service.storage().record_write(true);
        } else if status.is_success() {
            state.service.storage().record_write(false);
        }
    }
    response
}
