//! `POST /api/v1/design`: k_s and c_s for a target body frequency and damping ratio.

use super::error::ApiResult;
use super::extract::AppJson;
use crate::model::design::{Design, DesignError, design};
use crate::model::params::{Params, ParamsInput};
use crate::model::validation::{Checker, ValidationError};
use axum::Json;
use serde::Deserialize;

/// Largest damping ratio a design may target: beyond it the body mode barely oscillates.
pub const MAX_TARGET_ZETA: f64 = 0.95;

/// Body of `POST /api/v1/design`: masses and tire, and the body-mode targets.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct DesignRequest {
    /// Sprung mass m_s [kg].
    pub m_s: f64,
    /// Unsprung mass m_u [kg].
    pub m_u: f64,
    /// Tire stiffness k_t [N/m].
    pub k_t: f64,
    /// Tire damping c_t [N·s/m], default 0.
    #[serde(default)]
    pub c_t: f64,
    /// Target body natural frequency |λ|/2π [Hz], e.g. 1 (Gillespie's comfort target).
    pub target_f_hz: f64,
    /// Target body damping ratio [-], e.g. 0.3.
    pub target_zeta: f64,
}

impl DesignRequest {
    /// Validates and designs.
    ///
    /// # Errors
    /// Invalid fields, or a target out of reach (pointer `/target_f_hz`).
    pub fn evaluate(&self) -> Result<Design, ValidationError> {
        let mut check = Checker::new();
        let base = ParamsInput::from(Params {
            m_s: self.m_s,
            m_u: self.m_u,
            k_s: 1.0,
            c_s: 0.0,
            k_t: self.k_t,
            c_t: self.c_t,
        });
        base.check_into("", &mut check);
        check.within("/target_f_hz", self.target_f_hz, 1e-3, 1e3);
        if !(self.target_zeta.is_finite()
            && self.target_zeta > 0.0
            && self.target_zeta <= MAX_TARGET_ZETA)
        {
            check.push(
                "/target_zeta",
                format!(
                    "must be > 0 and at most {MAX_TARGET_ZETA}, got {}",
                    self.target_zeta
                ),
            );
        }
        let base = check.finish(base)?.validate("")?;
        design(&base, self.target_f_hz, self.target_zeta).map_err(|e| match e {
            DesignError::TireTooSoft | DesignError::NoSolution => {
                ValidationError::single("/target_f_hz", e.to_string())
            }
        })
    }
}

/// Designs k_s and c_s on the exact 2-DOF model; returns them with the modal table and the
/// 1-DOF estimate.
#[utoipa::path(post, path = "/design", tag = "model", request_body = DesignRequest,
    responses((status = 200, body = Design), (status = 422, description = "invalid field or unreachable target")))]
pub async fn create_design(AppJson(request): AppJson<DesignRequest>) -> ApiResult<Json<Design>> {
    Ok(Json(request.evaluate()?))
}
