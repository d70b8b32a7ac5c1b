//! Jobs: status and progress, and cancellation.

use super::AppState;
use super::error::ApiResult;
use super::extract::{Acting, AppPath};
use super::locale;
use crate::store::JobId;
use crate::wire::views::JobView;
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;

#[utoipa::path(get, path = "/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "job id")),
    responses((status = 200, body = JobView), (status = 404, description = "no such job")))]
pub async fn get_job(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<Json<JobView>> {
    let job = state.service.job(&actor, &JobId::from_client(&id)).await?;
    Ok(Json(JobView::of(&job, locale::current())))
}

#[utoipa::path(delete, path = "/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "job id")),
    responses((status = 200, body = JobView, description = "cancelled"),
        (status = 202, body = JobView, description = "cancel requested"),
        (status = 404, description = "no such job"),
        (status = 409, description = "already finished")))]
pub async fn cancel_job(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<(StatusCode, Json<JobView>)> {
    let (job, cancelled) = state
        .service
        .cancel_job(&actor, &JobId::from_client(&id))
        .await?;
    let status = if cancelled {
        StatusCode::OK
    } else {
        StatusCode::ACCEPTED
    };
    Ok((status, Json(JobView::of(&job, locale::current()))))
}
