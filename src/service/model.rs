//! The synchronous model calculations: modes and frequency response of a parameter set,
//! the suspension that gives a body mode, and the mapping between bench and full car.

use super::ServiceError;
use crate::model::design::{Design, DesignError, DesignTarget, design};
use crate::model::modal::modal_table;
use crate::model::params::{ParamSet, Params};
use crate::model::response::{FrequencyGrid, frequency_response};
use crate::model::similitude::{Scaling, groups};
use crate::model::validation::ValidationError;
use crate::wire::model::{ModalResponse, ScaleResponse};

/// Modes and frequency response of `params` on `grid`.
#[must_use]
pub fn modal(params: &Params, grid: &FrequencyGrid) -> ModalResponse {
    ModalResponse {
        params: *params,
        modal: modal_table(params),
        frequency_response: frequency_response(params, grid),
    }
}

/// The suspension (k_s, c_s) that gives the target's body mode on the exact 2-DOF modes.
///
/// # Errors
/// `invalid_parameters` at `/target_f_hz` when no suspension reaches the target.
pub fn design_suspension(target: &DesignTarget) -> Result<Design, ServiceError> {
    design(&target.base, target.f_hz, target.zeta).map_err(|e| match e {
        DesignError::TireTooSoft | DesignError::NoSolution => {
            ValidationError::single("/target_f_hz", e.to_string()).into()
        }
    })
}

/// Maps the parameters and metrics of `s`.
///
/// # Errors
/// `invalid_parameters` at `/scale` when the mapped set leaves the accepted ranges.
pub fn scale(s: &Scaling) -> Result<ScaleResponse, ServiceError> {
    let (mapped, mapped_terms) = s.factors.params(&s.params, &s.terms);
    // The mapped set must itself be valid (a huge scale can leave the accepted ranges).
    let out = ParamSet::from_parts(mapped, mapped_terms);
    out.validate("/scale")?;
    let metrics = s
        .metrics
        .iter()
        .filter_map(|(name, value)| Some((name.clone(), value * s.factors.metric(name)?)))
        .collect();
    Ok(ScaleResponse {
        params: out,
        direction: s.direction,
        factors: s.factors,
        groups_before: groups(&s.params, &s.terms),
        groups_after: groups(&mapped, &mapped_terms),
        metrics,
    })
}
