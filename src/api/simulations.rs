//! `POST /api/v1/simulations`: validate, commit the job, optionally wait for it.

use super::error::{ApiError, ApiResult};
use super::extract::{Acting, AppJson, AppQuery};
use super::idempotency::{IdempotencyKey, KeyHeader};
use super::locale;
use super::{AppState, located};
use crate::service::Submit;
use crate::wire::simulation::SimulationRequest;
use crate::wire::views::RunView;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::Response;
use serde::Deserialize;
use std::time::Duration;

/// Longest `?wait=` [s].
pub const MAX_WAIT_S: f64 = 60.0;

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct WaitQuery {
    /// Seconds to wait for the result (0–60): 201 with the finished run, or 202 if not done.
    #[param(minimum = 0, maximum = 60)]
    pub wait: Option<f64>,
}

/// Checks `?wait=`: `None` for no wait (absent or 0).
///
/// # Errors
/// `invalid_parameters` outside 0–60 s.
pub fn parse_wait(wait: Option<f64>) -> ApiResult<Option<Duration>> {
    match wait {
        None => Ok(None),
        Some(w) if w.is_finite() && (0.0..=MAX_WAIT_S).contains(&w) => {
            Ok((w > 0.0).then(|| Duration::from_secs_f64(w)))
        }
        Some(_) => Err(ApiError::bad_parameter(
            "wait",
            format!("wait must be 0 to {MAX_WAIT_S} seconds"),
        )),
    }
}

/// Queues a simulation.
#[utoipa::path(post, path = "/simulations", tag = "simulations", params(WaitQuery, KeyHeader),
    request_body = SimulationRequest,
    responses(
        (status = 201, body = RunView, description = "finished within `wait`"),
        (status = 202, body = RunView, description = "queued"),
        (status = 400, description = "malformed JSON"),
        (status = 422, description = "invalid field, with `pointer`"),
        (status = 429, description = "queue full, with Retry-After")))]
pub async fn create_simulation(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppQuery(q): AppQuery<WaitQuery>,
    key: IdempotencyKey,
    AppJson(request): AppJson<SimulationRequest>,
) -> ApiResult<Response> {
    let how = Submit {
        wait: parse_wait(q.wait)?,
        retry: key.retry("simulations", &request),
    };
    let sim = request.validate(state.service.limits().max_samples)?;
    let done = state.service.simulate(&actor, sim, &how).await?;
    let location = format!("/api/v1/runs/{}", done.value.id);
    Ok(created_or_accepted(
        done.finished,
        &location,
        RunView::of(&done.value, locale::current()),
    ))
}

/// 201 when the job finished within the wait, 202 otherwise, with the resource's
/// `Location`.
pub fn created_or_accepted(
    finished: bool,
    location: &str,
    body: impl serde::Serialize,
) -> Response {
    let status = if finished {
        StatusCode::CREATED
    } else {
        StatusCode::ACCEPTED
    };
    located(status, location, body)
}
