//! `POST /api/v1/fits` and `GET /api/v1/fits/{id}`: parameter identification from an
//! experiment's track, run as a job.

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::extract::{AppJson, AppPath, AppQuery};
use super::simulations::{WaitQuery, parse_wait};
use super::studies::{self, StudyView};
use crate::analysis::fit_request::FitRequest;
use crate::model::validation::ValidationError;
use crate::sim::fit_job::{FitJob, TRACK_CHANNELS, track_of};
use crate::store::StoreError;
use axum::Json;
use axum::extract::State;
use axum::response::Response;

/// Queues a fit of the model to an experiment's track.
///
/// The result (at `GET /api/v1/fits/{id}`) holds the fitted values with standard errors
/// and correlations, RMS residuals before and after, iterations and the stop reason, the
/// model-choice table (viscous vs viscous + Coulomb, AIC/BIC, verdict) and the id of the
/// stored simulated run of the fitted model.
#[utoipa::path(post, path = "/fits", tag = "fits", params(WaitQuery), request_body = FitRequest,
    responses(
        (status = 201, body = StudyView, description = "finished within `wait`"),
        (status = 202, body = StudyView, description = "queued"),
        (status = 422, description = "invalid field or unusable experiment, with `pointer`"),
        (status = 429, description = "queue full")))]
pub async fn create_fit(
    State(state): State<AppState>,
    AppQuery(q): AppQuery<WaitQuery>,
    AppJson(request): AppJson<FitRequest>,
) -> ApiResult<Response> {
    let wait = parse_wait(q.wait)?;
    let bad_experiment =
        |message: String| ApiError::from(ValidationError::single("/experiment", message));
    let run = match state.store.get_run(&request.experiment).await {
        Ok(run) => run,
        Err(StoreError::NotFound) => {
            return Err(bad_experiment("no run with that id".into()));
        }
        Err(e) => return Err(e.into()),
    };
    if run.kind != "experiment" {
        return Err(bad_experiment(format!(
            "run {} is a {}, not an experiment",
            run.id, run.kind
        )));
    }
    let channels = state.store.get_channels(run.seq, &TRACK_CHANNELS).await?;
    let track = track_of(&channels).map_err(bad_experiment)?;
    request.validate(&track)?;
    let job = FitJob {
        request,
        experiment_seq: run.seq,
        experiment_name: run.name,
    };
    let spec_json = serde_json::to_string(&job).map_err(|_| ApiError::internal())?;
    studies::submit(&state, "fit", &spec_json, wait).await
}

/// A fit's status, progress and result.
#[utoipa::path(get, path = "/fits/{id}", tag = "fits",
    params(("id" = String, Path, description = "fit id")),
    responses((status = 200, body = StudyView), (status = 404, description = "no such fit")))]
pub async fn get_fit(
    State(state): State<AppState>,
    AppPath(id): AppPath,
) -> ApiResult<Json<StudyView>> {
    Ok(Json(StudyView::from_row(
        studies::get(&state, "fit", &id).await?,
    )?))
}
