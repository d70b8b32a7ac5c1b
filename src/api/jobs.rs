//! Jobs: status and progress, and cancellation.

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::extract::AppPath;
use super::runs::not_found;
use super::views::JobView;
use crate::store::jobs::CancelOutcome;
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;

/// A job's status, progress (0–1), timestamps and error.
#[utoipa::path(get, path = "/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "job id")),
    responses((status = 200, body = JobView), (status = 404, description = "no such job")))]
pub async fn get_job(
    State(state): State<AppState>,
    AppPath(id): AppPath,
) -> ApiResult<Json<JobView>> {
    Ok(Json(
        state
            .store
            .get_job(&id)
            .await
            .map_err(not_found("job"))?
            .into(),
    ))
}

/// Cancels a job: at once when queued (200), at its next progress check when running (202).
#[utoipa::path(delete, path = "/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "job id")),
    responses((status = 200, body = JobView, description = "cancelled"),
        (status = 202, body = JobView, description = "cancel requested"),
        (status = 404, description = "no such job"),
        (status = 409, description = "already finished")))]
pub async fn cancel_job(
    State(state): State<AppState>,
    AppPath(id): AppPath,
) -> ApiResult<(StatusCode, Json<JobView>)> {
    let outcome = state
        .store
        .cancel_job(&id)
        .await
        .map_err(not_found("job"))?;
    let job: JobView = state.store.get_job(&id).await?.into();
    match outcome {
        CancelOutcome::Cancelled => Ok((StatusCode::OK, Json(job))),
        CancelOutcome::Requested => Ok((StatusCode::ACCEPTED, Json(job))),
        CancelOutcome::AlreadyFinished => Err(ApiError::new(
            StatusCode::CONFLICT,
            "job_finished",
            "Job already finished",
            format!("the job has already {}", job.status),
        )),
    }
}
