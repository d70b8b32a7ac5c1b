//! The bodies of the synchronous model calculations: `POST /api/v1/modal` (modes and
//! frequency response), `/design` (k_s and c_s for a target body mode) and `/scale`
//! (bench ↔ full car). Each request converts into the domain values the calculations
//! take, with pointers relative to its body.

use crate::model::design::DesignTarget;
use crate::model::modal::ModalTable;
use crate::model::params::{ParamSet, Params};
use crate::model::response::{FrequencyGrid, FrequencyResponse};
use crate::model::similitude::{Direction, Factors, Groups, Scale, Scaling, TimeScaling};
use crate::model::validation::{Checker, ValidationError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Largest body damping ratio a design may ask for.
pub const MAX_TARGET_ZETA: f64 = 0.95;

/// Body of `POST /api/v1/modal`.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ModalRequest {
    pub params: ParamSet,
    /// Lowest frequency of the response [Hz] (default 0.1).
    pub f_min_hz: Option<f64>,
    /// Highest frequency of the response [Hz] (default 50).
    pub f_max_hz: Option<f64>,
    /// Points of the response, log-spaced (default 500).
    pub points: Option<usize>,
}

/// Answer of `POST /api/v1/modal`.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ModalResponse {
    pub params: Params,
    pub modal: ModalTable,
    pub frequency_response: FrequencyResponse,
}

impl TryFrom<&ModalRequest> for (Params, FrequencyGrid) {
    type Error = ValidationError;

    fn try_from(r: &ModalRequest) -> Result<Self, ValidationError> {
        let defaults = FrequencyGrid::default();
        let grid = FrequencyGrid {
            f_min_hz: r.f_min_hz.unwrap_or(defaults.f_min_hz),
            f_max_hz: r.f_max_hz.unwrap_or(defaults.f_max_hz),
            points: r.points.unwrap_or(defaults.points),
        };
        match (r.params.validate("/params"), grid.validate()) {
            (Ok(p), Ok(g)) => Ok((p, g)),
            (Err(mut a), Err(b)) => {
                a.errors.extend(b.errors);
                Err(a)
            }
            (Err(e), _) | (_, Err(e)) => Err(e),
        }
    }
}

/// Body of `POST /api/v1/design`: the bench without its suspension, and the body mode
/// wanted.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct DesignRequest {
    /// Sprung mass [kg].
    pub m_s: f64,
    /// Unsprung mass [kg].
    pub m_u: f64,
    /// Tire stiffness [N/m].
    pub k_t: f64,
    /// Tire damping [N·s/m]; 0 when absent.
    #[serde(default)]
    pub c_t: f64,
    /// Body-mode natural frequency wanted [Hz].
    pub target_f_hz: f64,
    /// Body-mode damping ratio wanted, 0 < ζ ≤ 0.95.
    pub target_zeta: f64,
}

impl TryFrom<&DesignRequest> for DesignTarget {
    type Error = ValidationError;

    fn try_from(r: &DesignRequest) -> Result<Self, ValidationError> {
        let mut check = Checker::new();
        let base = ParamSet::from(Params {
            m_s: r.m_s,
            m_u: r.m_u,
            k_s: 1.0,
            c_s: 0.0,
            k_t: r.k_t,
            c_t: r.c_t,
        });
        base.check_into("", &mut check);
        check.within("/target_f_hz", r.target_f_hz, 1e-3, 1e3);
        if !(r.target_zeta.is_finite() && r.target_zeta > 0.0 && r.target_zeta <= MAX_TARGET_ZETA) {
            check.push(
                "/target_zeta",
                format!(
                    "must be > 0 and at most {MAX_TARGET_ZETA}, got {}",
                    r.target_zeta
                ),
            );
        }
        let base = check.finish(base)?.validate("")?;
        Ok(Self {
            base,
            f_hz: r.target_f_hz,
            zeta: r.target_zeta,
        })
    }
}

/// A scale as requested: length scale, time scaling and an optional mass scale.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ScaleInput {
    /// λ_L = full-car length / bench length, e.g. 10 [-].
    pub length_scale: f64,
    /// `froude` (default: time scales with √λ_L) or `frequency` (bench and car share
    /// frequencies).
    #[serde(default)]
    pub time_scaling: TimeScaling,
    /// λ_M = full-car mass / bench mass [-]; λ_L³ when absent.
    #[serde(default)]
    pub mass_scale: Option<f64>,
}

impl From<ScaleInput> for Scale {
    fn from(s: ScaleInput) -> Self {
        Self {
            length_scale: s.length_scale,
            time_scaling: s.time_scaling,
            mass_scale: s.mass_scale,
        }
    }
}

/// Body of `POST /api/v1/scale`.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ScaleRequest {
    pub params: ParamSet,
    /// `to_full` (default: bench to car) or `to_model` (car to bench).
    #[serde(default)]
    pub direction: Direction,
    pub scale: ScaleInput,
    /// Metrics to map, named by their unit suffix (`_hz`, `_m`, `_m_s2`, `_s`, `_n`) or as
    /// dimensionless (`zeta`, `ratio`, `fraction`).
    #[serde(default)]
    pub metrics: BTreeMap<String, f64>,
}

/// Answer of `POST /api/v1/scale`.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ScaleResponse {
    pub params: ParamSet,
    pub direction: Direction,
    pub factors: Factors,
    pub groups_before: Groups,
    pub groups_after: Groups,
    pub metrics: BTreeMap<String, f64>,
}

impl TryFrom<&ScaleRequest> for Scaling {
    type Error = ValidationError;

    fn try_from(r: &ScaleRequest) -> Result<Self, ValidationError> {
        let mut check = Checker::new();
        r.params.check_into("/params", &mut check);
        let scale = Scale::from(r.scale);
        scale.check_into("/scale", &mut check);
        let factors = scale.factors().toward(r.direction);
        for (name, value) in &r.metrics {
            let pointer = format!("/metrics/{}", name.replace('~', "~0").replace('/', "~1"));
            check.finite(&pointer, *value);
            if factors.metric(name).is_none() {
                check.push(
                    pointer,
                    "name a metric by its unit: _hz, _m, _m_s2, _s, _n, or zeta/ratio/fraction",
                );
            }
        }
        check.finish(())?;
        Ok(Self {
            params: r.params.validate("/params")?,
            terms: r.params.terms(),
            direction: r.direction,
            factors,
            metrics: r.metrics.clone(),
        })
    }
}
