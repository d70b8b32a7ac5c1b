//! The body of `POST /api/v1/sweeps` (and of a `quartercar sweep` spec file) and its
//! validation into a [`SweepSpec`], with pointers relative to the body (`/base/…`,
//! `/vary/k_s/1`, `/scale/length_scale`).

use super::model::ScaleInput;
use super::simulation::SimulationRequest;
use crate::model::similitude::Scale;
use crate::model::sweep::{Metric, SweepSpec, Vary};
use crate::model::validation::{Checker, ValidationError};
use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

/// Body of `POST /api/v1/sweeps` and of a `quartercar sweep` spec file.
#[derive(Debug, Clone, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepRequest {
    /// The simulation every point starts from.
    pub base: SimulationRequest,
    /// Per parameter (`m_s m_u k_s c_s k_t c_t f_c_s f_c_u`): a list of values or a range,
    /// in the order the grid nests them (the last one changes fastest) and its columns
    /// follow.
    #[schema(value_type = Object)]
    pub vary: IndexMap<String, Vary>,
    /// Metrics to report (default all), always in the documented order.
    #[serde(default)]
    pub metrics: Option<Vec<Metric>>,
    /// Report at full-car scale too, with W_k at full-car frequencies.
    #[serde(default)]
    pub scale: Option<ScaleInput>,
    /// Indices of points whose full traces are stored as runs.
    #[serde(default)]
    pub store_traces: Vec<usize>,
}

impl SweepRequest {
    /// Validates the base (under the server's `max_samples`), every axis value, the grid
    /// size and the trace indices.
    ///
    /// # Errors
    /// Every invalid field, pointers relative to the body; a grid above the caps at `/vary`.
    pub fn validate(self, max_samples: usize) -> Result<SweepSpec, ValidationError> {
        let mut check = Checker::new();
        let base_params = self.base.params;
        let base = match self.base.validate(max_samples) {
            Ok(b) => Some(b),
            Err(e) => {
                for f in e.errors {
                    check.push(format!("/base{}", f.pointer), f.message);
                }
                None
            }
        };
        let scale = self.scale.map(Scale::from);
        let spec = SweepSpec::check(
            base,
            &base_params,
            self.vary.iter().map(|(name, vary)| (name.as_str(), vary)),
            self.metrics,
            scale.map(|s| s.factors()),
            self.store_traces,
            &mut check,
        );
        if let Some(scale) = &scale {
            scale.check_into("/scale", &mut check);
        }
        match spec {
            Some(spec) => check.finish(spec),
            None => Err(check
                .finish(())
                .err()
                .unwrap_or_else(|| ValidationError::single("/base", "invalid base"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn request(vary: serde_json::Value) -> SweepRequest {
        serde_json::from_value(json!({
            "base": {
                "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
                "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
                "duration_s": 2, "sample_rate_hz": 500
            },
            "vary": vary
        }))
        .unwrap()
    }

    #[test]
    fn grids_above_the_cap_and_bad_values_are_refused_with_pointers() {
        let err = request(json!({"k_s": {"from": 100, "to": 1000, "steps": 1000}, "c_s": {"from": 1, "to": 10, "steps": 1000}}))
            .validate(1 << 20)
            .unwrap_err();
        assert_eq!(err.pointer(), "/vary");
        let err = request(json!({"k_s": [100, -5], "banana": [1]}))
            .validate(1 << 20)
            .unwrap_err();
        let pointers: Vec<_> = err.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert_eq!(pointers, ["/vary/banana", "/vary/k_s/1"]);
    }

    #[test]
    fn axes_keep_the_order_written_and_metrics_take_the_documented_one() {
        let body = r#"{"base": {"params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8,
            "k_t": 10000}, "excitation": {"kind": "harmonic", "amplitude_m": 0.01,
            "frequency_hz": 2.9}, "duration_s": 2, "sample_rate_hz": 500},
            "vary": {"k_s": [100, 200], "c_s": [4, 8, 12]},
            "metrics": ["travel_rms_m", "body_f_hz", "travel_rms_m"]}"#;
        let spec = crate::wire::parse_json::<SweepRequest>(body.as_bytes())
            .unwrap()
            .validate(1 << 20)
            .unwrap();
        let names: Vec<&str> = spec.axes.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["k_s", "c_s"]);
        assert_eq!(spec.metrics, [Metric::BodyFHz, Metric::TravelRmsM]);
        // The last axis changes fastest.
        assert_eq!((spec.point(1).k_s, spec.point(1).c_s), (100.0, 8.0));
    }

    #[test]
    fn a_bad_base_is_reported_under_base() {
        let mut r = request(json!({"k_s": [100, 200]}));
        r.base.duration_s = -1.0;
        assert_eq!(
            r.validate(1 << 20).unwrap_err().pointer(),
            "/base/duration_s"
        );
    }
}
