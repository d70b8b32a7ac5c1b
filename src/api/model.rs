//! The synchronous model calculations: `POST /api/v1/modal`, `/design` and `/scale`.

use super::error::ApiResult;
use super::extract::AppJson;
use crate::model::design::{Design, DesignTarget};
use crate::model::similitude::Scaling;
use crate::service::model::{design_suspension, modal, scale as scale_params};
use crate::wire::model::{DesignRequest, ModalRequest, ModalResponse, ScaleRequest, ScaleResponse};
use axum::Json;

/// Modes (undamped, natural and damped frequencies, damping ratios) and the frequency
/// response of a parameter set.
#[utoipa::path(post, path = "/modal", tag = "model", request_body = ModalRequest,
    responses((status = 200, body = ModalResponse), (status = 422, description = "invalid field")))]
pub async fn compute_modal(
    AppJson(request): AppJson<ModalRequest>,
) -> ApiResult<Json<ModalResponse>> {
    let (params, grid) = <_>::try_from(&request)?;
    Ok(Json(modal(&params, &grid)))
}

/// k_s and c_s for a target body frequency and damping ratio.
#[utoipa::path(post, path = "/design", tag = "model", request_body = DesignRequest,
    responses((status = 200, body = Design), (status = 422, description = "invalid field or unreachable target")))]
pub async fn create_design(AppJson(request): AppJson<DesignRequest>) -> ApiResult<Json<Design>> {
    let target = DesignTarget::try_from(&request)?;
    Ok(Json(design_suspension(&target)?))
}

/// Maps a parameter set (and metrics) between the bench and a full car.
#[utoipa::path(post, path = "/scale", tag = "model", request_body = ScaleRequest,
    responses((status = 200, body = ScaleResponse), (status = 422, description = "invalid field")))]
pub async fn scale(AppJson(request): AppJson<ScaleRequest>) -> ApiResult<Json<ScaleResponse>> {
    let scaling = Scaling::try_from(&request)?;
    Ok(Json(scale_params(&scaling)?))
}
