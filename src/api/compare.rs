//! `GET|POST /api/v1/compare`: runs put side by side against a reference run (see
//! [`crate::service::compare`]).

use super::AppState;
use super::error::ApiResult;
use super::extract::{Acting, AppJson, AppQuery};
use crate::service::Actor;
use crate::service::compare::CompareResponse;
use crate::wire::compare::{CompareQuery, CompareRequest, CompareSpec};
use axum::Json;
use axum::extract::State;

async fn answer(
    state: &AppState,
    actor: &Actor,
    request: CompareRequest,
) -> ApiResult<Json<CompareResponse>> {
    let spec = CompareSpec::try_from(request)?;
    Ok(Json(state.service.compare(actor, &spec).await?.response))
}

/// Compares runs given as query parameters.
#[utoipa::path(get, path = "/compare", tag = "compare", params(CompareQuery),
    responses((status = 200, body = CompareResponse),
        (status = 404, description = "unknown run"), (status = 409, description = "a run not finished"),
        (status = 422, description = "bad query, missing channel, no overlap, more than 8 runs")))]
pub async fn get_compare(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppQuery(q): AppQuery<CompareQuery>,
) -> ApiResult<Json<CompareResponse>> {
    answer(&state, &actor, CompareRequest::try_from(q)?).await
}

/// Compares runs given as a JSON body.
#[utoipa::path(post, path = "/compare", tag = "compare", request_body = CompareRequest,
    responses((status = 200, body = CompareResponse),
        (status = 404, description = "unknown run"), (status = 422, description = "bad request")))]
pub async fn post_compare(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppJson(request): AppJson<CompareRequest>,
) -> ApiResult<Json<CompareResponse>> {
    answer(&state, &actor, request).await
}
