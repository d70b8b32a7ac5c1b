//! The body of `POST /api/v1/simulations` (and of a `quartercar simulate` spec file) and
//! its validation into a [`Simulation`], with the JSON pointer of every field at fault.
//!
//! The time grid is `t_k = k / sample_rate_hz` for `k = 0 ..= round(duration_s·sample_rate_hz)`,
//! both ends included (10 s at 1 kHz is 10 001 samples).

use super::excitation::excitation_from_json;
use crate::model::excitation::{Excitation, Initial};
use crate::model::grid::Grid;
use crate::model::params::ParamSet;
use crate::model::spec::{RunMeta, SimSpec, Simulation, sample_count};
use crate::model::validation::{Checker, ValidationError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The body of `POST /api/v1/simulations` and of a `quartercar simulate` spec file.
#[derive(Debug, Clone, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulationRequest {
    /// Run name; defaults to the excitation kind.
    #[serde(default)]
    pub name: Option<String>,
    pub params: ParamSet,
    /// Tagged by `kind`: none, release, step, harmonic, cam, chirp, bump, road, profile.
    #[schema(value_type = Excitation)]
    pub excitation: serde_json::Value,
    /// Initial state for `none` and the forced kinds (not with `release`).
    #[serde(default)]
    pub initial: Option<Initial>,
    /// Duration [s] from the first to the last sample.
    pub duration_s: f64,
    /// Sample rate of the output grid [Hz].
    pub sample_rate_hz: f64,
    /// Free-form labels, e.g. `{"group": "3", "load_kg": "2"}`.
    #[serde(default)]
    pub tags: BTreeMap<String, String>,
    #[serde(default)]
    pub notes: Option<String>,
}

impl SimulationRequest {
    /// Validates every field, with JSON pointers relative to the request body.
    ///
    /// # Errors
    /// Every invalid field found.
    pub fn validate(self, max_samples: usize) -> Result<Simulation, ValidationError> {
        let mut check = Checker::new();
        self.params.check_into("/params", &mut check);
        check.positive("/duration_s", self.duration_s);
        check.positive("/sample_rate_hz", self.sample_rate_hz);
        let n_samples = if check.is_clean() {
            match sample_count(self.duration_s, self.sample_rate_hz) {
                Some(n) if n <= max_samples => n,
                _ => {
                    check.push(
                        "/duration_s",
                        format!(
                            "duration_s × sample_rate_hz gives more than the {max_samples} samples allowed per run"
                        ),
                    );
                    0
                }
            }
        } else {
            0
        };
        let grid = Grid {
            n_samples,
            sample_rate_hz: self.sample_rate_hz,
        };
        let excitation = match excitation_from_json(self.excitation, "/excitation") {
            Ok(e) => {
                e.check_into("/excitation", &grid, &mut check);
                Some(e)
            }
            Err(e) => {
                for f in e.errors {
                    check.push(f.pointer, f.message);
                }
                None
            }
        };
        if let Some(initial) = &self.initial {
            initial.check_into("/initial", &mut check);
            if matches!(excitation, Some(Excitation::Release(_))) {
                check.push(
                    "/initial",
                    "a release sets the initial state itself: leave `initial` out",
                );
            }
        }
        let default_name = excitation.as_ref().map_or("simulation", Excitation::kind);
        let meta = RunMeta::checked(self.name, default_name, self.tags, self.notes, &mut check);
        let Some(excitation) = excitation else {
            return Err(check.finish(()).unwrap_err());
        };
        let params = match self.params.validate("/params") {
            Ok(p) => p,
            Err(_) => return Err(check.finish(()).unwrap_err()),
        };
        let terms = self.params.terms();
        excitation.check_start_into("/excitation", &params, &terms, &mut check);
        let initial = excitation
            .initial_state(&params)
            .unwrap_or_else(|| self.initial.unwrap_or_default().state());
        if excitation == Excitation::None && initial.iter().all(|v| *v == 0.0) {
            check.push(
                "/initial",
                "with no road input the bench starts at rest and stays there: give `initial` a \
                 non-zero z_s, z_u, v_s or v_u (e.g. {\"z_s\": 0.01}), or use a `release`",
            );
        }
        let spec = SimSpec {
            params,
            excitation,
            initial,
            duration_s: self.duration_s,
            sample_rate_hz: self.sample_rate_hz,
            n_samples,
        };
        check.finish(Simulation {
            meta,
            spec,
            initial_input: self.initial,
            terms,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::excitation::Lift;
    use crate::model::spec::DEFAULT_MAX_SAMPLES;
    use serde_json::json;

    fn request(body: serde_json::Value) -> SimulationRequest {
        serde_json::from_value(body).unwrap()
    }

    fn table1() -> serde_json::Value {
        json!({"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000})
    }

    #[test]
    fn ten_seconds_at_1_khz_is_10001_samples() {
        let sim = request(json!({
            "params": table1(), "excitation": {"kind": "none"}, "initial": {"z_s": 0.01},
            "duration_s": 10, "sample_rate_hz": 1000
        }))
        .validate(DEFAULT_MAX_SAMPLES)
        .unwrap();
        assert_eq!(sim.spec.n_samples, 10_001);
        assert_eq!(sim.meta.name, "none");
    }

    #[test]
    fn a_free_response_from_rest_points_at_initial() {
        for initial in [json!(null), json!({}), json!({"z_u": 0.0})] {
            let err = request(json!({
                "params": table1(), "excitation": {"kind": "none"}, "initial": initial,
                "duration_s": 1, "sample_rate_hz": 100
            }))
            .validate(DEFAULT_MAX_SAMPLES)
            .unwrap_err();
            assert_eq!(err.pointer(), "/initial", "{initial}");
        }
    }

    #[test]
    fn a_release_lifts_the_body_unless_told_and_a_pulling_bench_is_refused() {
        let release = |lift: serde_json::Value, params: serde_json::Value| {
            let mut excitation = json!({"kind": "release", "displacement_m": 0.18});
            if !lift.is_null() {
                excitation["lift"] = lift;
            }
            request(json!({"params": params, "excitation": excitation,
                "duration_s": 1, "sample_rate_hz": 100}))
            .validate(DEFAULT_MAX_SAMPLES)
        };
        let sim = release(json!(null), table1()).unwrap();
        assert!(
            matches!(sim.spec.excitation, Excitation::Release(r) if r.lift == Lift::Body),
            "{:?}",
            sim.spec.excitation
        );
        let err = release(json!("bench"), table1()).unwrap_err();
        assert_eq!(err.pointer(), "/excitation/lift");
        let mut lifting = table1();
        lifting["lift_off"] = json!(true);
        assert!(release(json!("bench"), lifting).is_ok());
    }

    #[test]
    fn too_many_samples_points_at_duration() {
        let err = request(json!({
            "params": table1(), "excitation": {"kind": "none"},
            "duration_s": 100, "sample_rate_hz": 1e5
        }))
        .validate(DEFAULT_MAX_SAMPLES)
        .unwrap_err();
        assert_eq!(err.pointer(), "/duration_s");
    }

    #[test]
    fn initial_with_release_is_a_conflict() {
        let err = request(json!({
            "params": table1(),
            "excitation": {"kind": "release", "displacement_m": 0.1},
            "initial": {"z_s": 0.1},
            "duration_s": 1, "sample_rate_hz": 100
        }))
        .validate(DEFAULT_MAX_SAMPLES)
        .unwrap_err();
        assert_eq!(err.pointer(), "/initial");
    }

    #[test]
    fn collects_errors_from_params_and_excitation_together() {
        let err = request(json!({
            "params": {"m_s": -1, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": -2},
            "duration_s": 1, "sample_rate_hz": 100
        }))
        .validate(DEFAULT_MAX_SAMPLES)
        .unwrap_err();
        let pointers: Vec<_> = err.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert_eq!(pointers, ["/params/m_s", "/excitation/frequency_hz"]);
    }
}
