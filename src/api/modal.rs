//! `POST /api/v1/modal`: modes and frequency response, computed synchronously.

use super::error::ApiResult;
use super::extract::AppJson;
use crate::model::modal::{ModalTable, modal_table};
use crate::model::params::{Params, ParamsInput};
use crate::model::response::{FrequencyGrid, FrequencyResponse, frequency_response};
use crate::model::validation::ValidationError;
use axum::Json;
use serde::{Deserialize, Serialize};

/// Body of `POST /api/v1/modal` and of a `quartercar modal` file.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ModalRequest {
    pub params: ParamsInput,
    /// Lowest frequency of the response grid [Hz] (default 0.1).
    pub f_min_hz: Option<f64>,
    /// Highest frequency [Hz] (default 20).
    pub f_max_hz: Option<f64>,
    /// Log-spaced points (default 200).
    pub points: Option<usize>,
}

/// Modes and frequency response of one parameter set.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ModalResponse {
    pub params: Params,
    pub modal: ModalTable,
    pub frequency_response: FrequencyResponse,
}

impl ModalRequest {
    /// Validates and computes.
    ///
    /// # Errors
    /// Invalid parameters or grid, with pointers.
    pub fn evaluate(&self) -> Result<ModalResponse, ValidationError> {
        let defaults = FrequencyGrid::default();
        let grid = FrequencyGrid {
            f_min_hz: self.f_min_hz.unwrap_or(defaults.f_min_hz),
            f_max_hz: self.f_max_hz.unwrap_or(defaults.f_max_hz),
            points: self.points.unwrap_or(defaults.points),
        };
        let params = self.params.validate("/params");
        let grid = grid.validate();
        let (params, grid) = match (params, grid) {
            (Ok(p), Ok(g)) => (p, g),
            (Err(mut a), Err(b)) => {
                a.errors.extend(b.errors);
                return Err(a);
            }
            (Err(e), _) | (_, Err(e)) => return Err(e),
        };
        Ok(ModalResponse {
            params,
            modal: modal_table(&params),
            frequency_response: frequency_response(&params, &grid),
        })
    }
}

/// Modal table and transmissibility of a parameter set.
#[utoipa::path(post, path = "/modal", tag = "model", request_body = ModalRequest,
    responses((status = 200, body = ModalResponse), (status = 422, description = "invalid field")))]
pub async fn compute_modal(
    AppJson(request): AppJson<ModalRequest>,
) -> ApiResult<Json<ModalResponse>> {
    Ok(Json(request.evaluate()?))
}
