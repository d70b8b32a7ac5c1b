//! `POST /api/v1/scale`: map a parameter set (and metrics) between the bench and a car.

use super::error::ApiResult;
use super::extract::AppJson;
use crate::model::params::ParamsInput;
use crate::model::similitude::{Direction, Factors, Groups, ScaleInput, groups};
use crate::model::validation::{Checker, ValidationError};
use axum::Json;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Body of `POST /api/v1/scale`.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ScaleRequest {
    /// The parameters to map (bench values for `to_full`, car values for `to_model`).
    pub params: ParamsInput,
    #[serde(default)]
    pub direction: Direction,
    pub scale: ScaleInput,
    /// Metrics to map, named with their unit suffix (`_hz`, `_m`, `_m_s2`, `_s`, `_n`)
    /// or dimensionless (`…zeta`, `…ratio`, `…fraction`).
    #[serde(default)]
    pub metrics: BTreeMap<String, f64>,
}

/// The mapped parameters and metrics, the factors used, and the invariant groups.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ScaleResponse {
    pub params: ParamsInput,
    pub direction: Direction,
    /// Factors applied (target / source).
    pub factors: Factors,
    pub groups_before: Groups,
    pub groups_after: Groups,
    pub metrics: BTreeMap<String, f64>,
}

impl ScaleRequest {
    /// Validates and maps.
    ///
    /// # Errors
    /// Invalid fields with pointers; unknown metric units at `/metrics/NAME`.
    pub fn evaluate(&self) -> Result<ScaleResponse, ValidationError> {
        let mut check = Checker::new();
        self.params.check_into("/params", &mut check);
        self.scale.check_into("/scale", &mut check);
        let factors = self.scale.factors().toward(self.direction);
        let mut metrics = BTreeMap::new();
        for (name, value) in &self.metrics {
            let pointer = format!("/metrics/{}", name.replace('~', "~0").replace('/', "~1"));
            check.finite(&pointer, *value);
            match factors.metric(name) {
                Some(f) => {
                    metrics.insert(name.clone(), value * f);
                }
                None => check.push(
                    pointer,
                    "name a metric by its unit: _hz, _m, _m_s2, _s, _n, or zeta/ratio/fraction",
                ),
            }
        }
        check.finish(())?;
        let params = self.params.validate("/params")?;
        let terms = self.params.terms();
        let (mapped, mapped_terms) = factors.params(&params, &terms);
        // The mapped set must itself be valid (a huge scale can leave the accepted ranges).
        let out = ParamsInput::from_parts(mapped, mapped_terms);
        out.validate("/scale")?;
        Ok(ScaleResponse {
            params: out,
            direction: self.direction,
            factors,
            groups_before: groups(&params, &terms),
            groups_after: groups(&mapped, &mapped_terms),
            metrics,
        })
    }
}

/// Maps parameters and metrics between the 1:10 bench and a full car by similitude.
#[utoipa::path(post, path = "/scale", tag = "model", request_body = ScaleRequest,
    responses((status = 200, body = ScaleResponse), (status = 422, description = "invalid field")))]
pub async fn scale(AppJson(request): AppJson<ScaleRequest>) -> ApiResult<Json<ScaleResponse>> {
    Ok(Json(request.evaluate()?))
}
