//! The body of `POST /api/v1/fits` (and of `quartercar fit`), its validation against the
//! experiment's track, and the start values taken from the track when not given.
//!
//! Start values not in the request come from the track (release runs):
//! - `offset`: mean sprung height over the last 20 % of the track [m] (where it has settled);
//! - `z0`: first sprung height minus `offset` [m] (the bench is held before release);
//! - `t0`: the time of the sample before the first that has moved by more than 10 % of
//!   `z0` from the first [s] (`t[0]` with an excitation);
//! - `offset_u`: mean unsprung height over the last 20 % [m], when `z_u` is fitted.

use super::excitation::excitation_from_json;
use crate::analysis::identify::{FitParam, FitSpec, Track};
use crate::model::excitation::{Excitation, Lift, check_release_lift};
use crate::model::grid::Grid;
use crate::model::params::ParamSet;
use crate::model::spec::sample_count;
use crate::model::validation::{Checker, ValidationError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Most free parameters of one fit.
pub const MAX_FREE: usize = 12;

/// Start values of the track parameters; each is estimated from the track when absent.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StartValues {
    /// Equilibrium height of the sprung marker [m].
    pub offset: Option<f64>,
    /// Equilibrium height of the unsprung marker [m].
    pub offset_u: Option<f64>,
    /// Release time in the track's clock [s].
    pub t0: Option<f64>,
    /// Release displacement above equilibrium [m].
    pub z0: Option<f64>,
}

/// Body of `POST /api/v1/fits`.
#[derive(Debug, Clone, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FitRequest {
    /// Id of the experiment run whose track is fitted (ignored by `quartercar fit`).
    #[serde(default)]
    pub experiment: String,
    /// Tracked channels to fit: `["z_s"]` (default) or `["z_s", "z_u"]`.
    #[serde(default = "default_channels")]
    pub channels: Vec<String>,
    /// Start values of the model parameters (also the values of those not free), with the
    /// nonlinear options (`f_c_s`, `f_c_u`, `lift_off`, `bump_stop`).
    pub model: ParamSet,
    /// Parameters to fit: `m_s m_u k_s c_s k_t c_t f_c_s f_c_u offset offset_u t0 z0`.
    pub free: Vec<FitParam>,
    /// Optional `[lo, hi]` per free parameter.
    #[serde(default)]
    #[schema(value_type = Object)]
    pub bounds: BTreeMap<FitParam, [f64; 2]>,
    /// A road excitation that drove the bench (from rest); absent for a release.
    #[serde(default)]
    #[schema(value_type = Option<Object>)]
    pub excitation: Option<serde_json::Value>,
    /// How the bench was lifted before a release: `body` (default, the wheel in balance)
    /// or `bench` (both masses, which needs `lift_off` in the model once the lift exceeds
    /// the tire's static deflection).
    #[serde(default)]
    pub lift: Lift,
    #[serde(default)]
    pub start: StartValues,
    /// Also fit viscous and viscous + Coulomb models for the model-choice table (default true).
    #[serde(default = "yes")]
    pub compare_models: bool,
}

fn default_channels() -> Vec<String> {
    vec!["z_s".to_string()]
}

fn yes() -> bool {
    true
}

/// Mean of the last fifth of `x`.
fn settled(x: &[f64]) -> f64 {
    // Gaps (NaN) of an unsprung track are left out: the tail's marked heights, or all of
    // the track's when the tail has none.
    let mean = |values: &[f64]| {
        let marked = values.iter().filter(|v| !v.is_nan());
        let (sum, count) = marked.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
        (count > 0).then(|| sum / count as f64)
    };
    mean(&x[x.len() - (x.len() / 5).max(1)..])
        .or_else(|| mean(x))
        .unwrap_or(0.0)
}

impl FitRequest {
    /// Whether the unsprung track is fitted too.
    #[must_use]
    pub fn uses_z_u(&self) -> bool {
        self.channels.iter().any(|c| c == "z_u")
    }

    /// Validates the request against `track` (whose `z_u` must be present when asked for)
    /// and fills the start values from it.
    ///
    /// # Errors
    /// Every invalid field, with pointers relative to the request body.
    pub fn validate(&self, track: &Track<'_>) -> Result<FitSpec, ValidationError> {
        let mut check = Checker::new();
        self.model.check_into("/model", &mut check);
        for (i, c) in self.channels.iter().enumerate() {
            if c != "z_s" && c != "z_u" {
                check.push(format!("/channels/{i}"), "channels are `z_s` and `z_u`");
            } else if c == "z_u" && track.z_u.is_none() {
                check.push(format!("/channels/{i}"), "this experiment has no z_u track");
            }
        }
        if !self.channels.iter().any(|c| c == "z_s") {
            check.push(
                "/channels",
                "the sprung track `z_s` is always fitted: list it",
            );
        }
        let mut free = Vec::new();
        if self.free.is_empty() || self.free.len() > MAX_FREE {
            check.push("/free", format!("list 1 to {MAX_FREE} parameters to fit"));
        }
        for (i, p) in self.free.iter().enumerate() {
            if free.contains(p) {
                check.push(
                    format!("/free/{i}"),
                    format!("`{}` is listed twice", p.name()),
                );
            } else if *p == FitParam::Z0 && self.excitation.is_some() {
                check.push(
                    format!("/free/{i}"),
                    "`z0` is the release displacement: a driven run starts from rest",
                );
            } else if *p == FitParam::OffsetU && !self.uses_z_u() {
                check.push(format!("/free/{i}"), "`offset_u` needs the `z_u` channel");
            } else {
                free.push(*p);
            }
        }
        if self.uses_z_u() && !free.contains(&FitParam::OffsetU) {
            free.push(FitParam::OffsetU);
        }
        let mut bounds = BTreeMap::new();
        for (p, [lo, hi]) in &self.bounds {
            let pointer = format!("/bounds/{}", p.name());
            if !self.free.contains(p) {
                check.push(pointer, "bounds apply to free parameters only");
            } else if !(lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite()) {
                check.push(pointer, "must be [lo, hi] with finite lo < hi");
            } else if p.is_positive() && *lo < 0.0 {
                check.push(pointer, "a physical parameter cannot be negative");
            } else {
                bounds.insert(*p, (*lo, *hi));
            }
        }
        for (name, v) in [
            ("offset", self.start.offset),
            ("offset_u", self.start.offset_u),
            ("t0", self.start.t0),
            ("z0", self.start.z0),
        ] {
            if let Some(v) = v {
                check.within(&format!("/start/{name}"), v, -1e3, 1e3);
            }
        }
        let n_residuals = track.t.len() * if self.uses_z_u() { 2 } else { 1 };
        if n_residuals <= free.len() + 1 {
            check.push(
                "/experiment",
                format!(
                    "the track has {n_residuals} values: too few for {} free parameters",
                    free.len()
                ),
            );
        }
        let span = track.t[track.t.len() - 1] - track.t[0];
        let excitation = match &self.excitation {
            None => None,
            Some(e) => match excitation_from_json(e.clone(), "/excitation") {
                Ok(e) => {
                    let grid = Grid {
                        n_samples: sample_count(span.max(1e-3), 1000.0).unwrap_or(2),
                        sample_rate_hz: 1000.0,
                    };
                    e.check_into("/excitation", &grid, &mut check);
                    if matches!(e, Excitation::Release(_)) {
                        check.push(
                            "/excitation",
                            "a release is the default: leave `excitation` out",
                        );
                    }
                    Some(e)
                }
                Err(err) => {
                    for f in err.errors {
                        check.push(f.pointer, f.message);
                    }
                    None
                }
            },
        };
        let params = self.model.validate("/model");
        let Ok(params) = params else {
            return Err(check.finish(()).unwrap_err());
        };
        let offset = self.start.offset.unwrap_or_else(|| settled(track.z_s));
        let z0 = self.start.z0.unwrap_or(track.z_s[0] - offset);
        let t0 = self.start.t0.unwrap_or_else(|| {
            if excitation.is_some() {
                return track.t[0];
            }
            let moved = track
                .z_s
                .iter()
                .position(|z| (z - track.z_s[0]).abs() > 0.1 * z0.abs())
                .unwrap_or(0);
            track.t[moved.saturating_sub(1)]
        });
        if excitation.is_none() {
            check_release_lift(
                "/lift",
                self.lift,
                z0,
                &params,
                &self.model.terms(),
                &mut check,
            );
        }
        let offset_u = self
            .start
            .offset_u
            .or_else(|| track.z_u.map(settled))
            .unwrap_or(0.0);
        let mut spec = FitSpec {
            params,
            terms: self.model.terms(),
            excitation,
            lift: self.lift,
            offset_m: offset,
            offset_u_m: offset_u,
            t0_s: t0,
            z0_m: z0,
            free,
            bounds,
        };
        spec.clamp_starts_into_bounds(&[]);
        check_moved_starts(&spec, &mut check);
        check.finish(spec)
    }
}

/// Refuses bounds that moved a start value out of what a start may be. A start is moved
/// 1e-6 of its bounds' width inside them, so bounds far wider than the parameter's range
/// (`c_s` in [0, 1e15]) push even a start well inside them out of it.
fn check_moved_starts(spec: &FitSpec, check: &mut Checker) {
    let start = spec.start();
    let mut moved = Checker::new();
    ParamSet::from_parts(start.params, start.terms).check_into("", &mut moved);
    for (name, v) in [
        ("offset", start.offset_m),
        ("offset_u", start.offset_u_m),
        ("t0", start.t0_s),
        ("z0", start.z0_m),
    ] {
        moved.within(&format!("/{name}"), v, -1e3, 1e3);
    }
    let Err(e) = moved.finish(()) else {
        return;
    };
    for f in e.errors {
        let name = f.pointer.trim_start_matches('/');
        if spec.bounds.keys().any(|p| p.name() == name) {
            check.push(
                format!("/bounds/{name}"),
                format!(
                    "these bounds are too wide: they move the start value 1e-6 of their width                      inside them, where it {}",
                    f.message
                ),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn bounds_too_wide_for_the_start_value_are_refused() {
        // Found by fuzzing. A start value is moved 1e-6 of its bounds' width inside them:
        // c_s in [0, 1e15] started at 1e9 + 1 (past the accepted damping), and a width that
        // overflows (t0 in [-1e308, 1e308]) made the margin infinite and `clamp` panic.
        let (t, z) = track();
        let tr = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let fit = |bounds: serde_json::Value| {
            request(json!({
                "experiment": "x", "free": ["k_s", "c_s", "t0"], "bounds": bounds,
                "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000}
            }))
            .validate(&tr)
        };
        let err =
            fit(json!({"c_s": [0, 1_000_000_000_000_001_u64], "k_s": [50, 500]})).unwrap_err();
        assert_eq!(err.pointer(), "/bounds/c_s", "{err}");
        let err = fit(json!({"t0": [-1e308, 1e308]})).unwrap_err();
        assert_eq!(err.pointer(), "/bounds/t0", "{err}");
        // A start below its bounds goes 1e-6 of their width above the lower one.
        let err = fit(json!({"t0": [100, 1e300]})).unwrap_err();
        assert_eq!(err.pointer(), "/bounds/t0", "{err}");
        assert!(fit(json!({"t0": [-1e300, 1e300]})).is_ok());
        // Bounds of a sensible width keep their start, or move it just inside.
        let spec = fit(json!({"c_s": [0, 40], "k_s": [250, 500]})).unwrap();
        assert_eq!(spec.params.c_s, 8.0);
        assert!((spec.params.k_s - 250.0).abs() < 1e-3 && spec.params.k_s > 250.0);
    }

    #[test]
    fn a_bad_bound_is_pointed_at_by_its_parameter_name() {
        // Found by fuzzing: the map's keys are parameters, read as an enum, and the error
        // path lost them: the pointer was `/bounds/?/0`, which is nowhere in the body (and
        // an unknown name was `/bounds/?`).
        let body = br#"{"bounds":{"c_s":["none",40],"k_s":[50,500],"t0":[-1,1]},
            "channels":["z_s","z_u"],"compare_models":false,"experiment":"r1",
            "free":["k_s","c_s","k_t","z0","t0"],
            "model":{"c_s":8,"k_s":200,"k_t":10000,"m_s":1.6,"m_u":0.6},
            "start":{"offset":0.37,"t0":0.3}}"#;
        let err = crate::wire::parse_json::<FitRequest>(body).unwrap_err();
        assert!(
            matches!(&err, crate::wire::JsonError::Data { pointer, .. } if pointer == "/bounds/c_s/0"),
            "{err:?}"
        );
        let err = crate::wire::parse_json::<FitRequest>(
            br#"{"model":{"m_s":1,"m_u":1,"k_s":1,"c_s":1,"k_t":1},"free":["k_s"],"bounds":{"banana":[0,1]}}"#,
        )
        .unwrap_err();
        assert!(
            matches!(&err, crate::wire::JsonError::Data { pointer, message }
                if pointer == "/bounds/banana" && message.contains("unknown variant `banana`")),
            "{err:?}"
        );
        let free: Vec<FitParam> = serde_json::from_str(r#"["z0", "f_c_u"]"#).unwrap();
        assert_eq!(free, [FitParam::Z0, FitParam::FCU]);
        assert!(
            FitParam::ALL
                .iter()
                .zip(FitParam::NAMES)
                .all(|(p, n)| p.name() == n)
        );
    }

    #[test]
    fn the_settled_height_leaves_the_gaps_of_a_track_out() {
        let mut z = vec![0.2; 10];
        z[9] = f64::NAN;
        assert_eq!(settled(&z), 0.2);
        assert_eq!(settled(&[0.1, f64::NAN]), 0.1);
    }

    fn track() -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..100).map(|k| f64::from(k) / 60.0).collect();
        let z = t
            .iter()
            .map(|t| {
                if *t < 0.5 {
                    0.42
                } else {
                    0.37 + 0.05 * (-5.0 * (t - 0.5)).exp()
                }
            })
            .collect();
        (t, z)
    }

    fn request(body: serde_json::Value) -> FitRequest {
        serde_json::from_value(body).unwrap()
    }

    #[test]
    fn start_values_come_from_the_track() {
        let (t, z) = track();
        let tr = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let spec = request(json!({
            "experiment": "x", "free": ["k_s", "c_s", "offset"],
            "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000}
        }))
        .validate(&tr)
        .unwrap();
        assert!((spec.offset_m - 0.37).abs() < 0.005, "{}", spec.offset_m);
        assert!((spec.z0_m - 0.05).abs() < 0.005);
        // Released at 0.5 s: found within two frames.
        assert!((spec.t0_s - 0.5).abs() <= 2.0 / 60.0, "{}", spec.t0_s);
    }

    #[test]
    fn a_bench_lift_that_would_pull_the_tire_needs_lift_off() {
        let (t, z) = track();
        let tr = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let mut body = json!({
            "experiment": "x", "free": ["k_s"], "lift": "bench",
            "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000}
        });
        assert_eq!(
            request(body.clone()).validate(&tr).unwrap_err().pointer(),
            "/lift"
        );
        body["model"]["lift_off"] = json!(true);
        assert!(request(body.clone()).validate(&tr).is_ok());
        body.as_object_mut().unwrap().remove("lift");
        assert_eq!(request(body).validate(&tr).unwrap().lift, Lift::Body);
    }

    #[test]
    fn every_mistake_has_its_pointer() {
        let (t, z) = track();
        let tr = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let err = request(json!({
            "experiment": "x", "channels": ["z_s", "z_u"], "free": ["k_s", "k_s", "z0"],
            "bounds": {"c_s": [0, 1], "k_s": [5, 1]},
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 3},
            "model": {"m_s": 1.6, "m_u": 0.6, "k_s": -200, "c_s": 8, "k_t": 10000}
        }))
        .validate(&tr)
        .unwrap_err();
        let pointers: Vec<_> = err.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert_eq!(
            pointers,
            [
                "/model/k_s",
                "/channels/1",
                "/free/1",
                "/free/2",
                "/bounds/k_s",
                "/bounds/c_s"
            ]
        );
    }
}
