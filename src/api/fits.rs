//! `POST /api/v1/fits` and `GET /api/v1/fits/{id}`: parameter identification from an
//! experiment's track, run as a job.

use super::AppState;
use super::error::ApiResult;
use super::extract::{Acting, AppJson, AppPath, AppQuery};
use super::idempotency::{IdempotencyKey, KeyHeader};
use super::locale;
use super::simulations::{WaitQuery, created_or_accepted, parse_wait};
use crate::service::Submit;
use crate::store::{JobId, JobKind};
use crate::wire::fit::FitRequest;
use crate::wire::views::{StudyPage, StudyView};
use axum::Json;
use axum::extract::{RawQuery, State};
use axum::response::Response;

/// Queues a fit of the model to an experiment's track.
///
/// The result (at `GET /api/v1/fits/{id}`) holds the fitted values with standard errors
/// and correlations, RMS residuals before and after, iterations and the stop reason, the
/// model-choice table (viscous vs viscous + Coulomb, AIC/BIC, verdict) and the id of the
/// stored simulated run of the fitted model.
#[utoipa::path(post, path = "/fits", tag = "fits", params(WaitQuery, KeyHeader), request_body = FitRequest,
    responses(
        (status = 201, body = StudyView, description = "finished within `wait`"),
        (status = 202, body = StudyView, description = "queued"),
        (status = 422, description = "invalid field or unusable experiment, with `pointer`"),
        (status = 429, description = "queue full")))]
pub async fn create_fit(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppQuery(q): AppQuery<WaitQuery>,
    key: IdempotencyKey,
    AppJson(request): AppJson<FitRequest>,
) -> ApiResult<Response> {
    let how = Submit {
        wait: parse_wait(q.wait)?,
        retry: key.retry("fits", &request),
    };
    let done = state.service.fit(&actor, request, &how).await?;
    let view = StudyView::of(&done.value, locale::current());
    let location = view.links.get("self").cloned().unwrap_or_default();
    Ok(created_or_accepted(done.finished, &location, view))
}

/// Lists fits, newest first, each with its result once succeeded.
#[utoipa::path(get, path = "/fits", tag = "fits", params(super::studies::StudyListQuery),
    responses((status = 200, body = StudyPage), (status = 422, description = "bad query, with `parameter`")))]
pub async fn list_fits(
    State(state): State<AppState>,
    Acting(actor): Acting,
    RawQuery(raw): RawQuery,
) -> ApiResult<Json<StudyPage>> {
    Ok(Json(
        super::studies::list(&state, &actor, JobKind::Fit, raw.as_deref()).await?,
    ))
}

/// A fit's status, progress and result.
#[utoipa::path(get, path = "/fits/{id}", tag = "fits",
    params(("id" = String, Path, description = "fit id")),
    responses((status = 200, body = StudyView), (status = 404, description = "no such fit")))]
pub async fn get_fit(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<Json<StudyView>> {
    let job = state
        .service
        .study(&actor, JobKind::Fit, &JobId::from_client(&id))
        .await?;
    Ok(Json(StudyView::of(&job, locale::current())))
}
