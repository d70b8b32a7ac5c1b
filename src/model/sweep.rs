//! Parameter sweeps: a base simulation, a Cartesian grid of parameter values, and summary
//! metrics per grid point (no samples kept).
//!
//! Each varied parameter is a list of values or `{"from", "to", "steps", "scale"}` with
//! `steps` points spaced linearly or logarithmically, both ends included. Points are
//! enumerated row-major: the last parameter in `vary` (in name order) changes fastest.
//! Grids above [`MAX_POINTS`] points, or above [`MAX_WORK`] point-samples, are refused.
//!
//! Linear points run on the batched SIMD engine ([`super::batch`]); when the base has a
//! nonlinear term on, each point runs on the adaptive integrator and is summarised by
//! [`RunSummary::of_series`]. Modal metrics are those of the point's linear part.
//!
//! Metrics (bench scale, SI):
//! `body_f_hz`, `body_zeta`, `wheel_hop_f_hz`, `wheel_hop_zeta` (natural frequency |λ|/2π
//! and damping ratio of each mode), `a_s_rms_m_s2`, `a_s_wk_rms_m_s2` (ISO 2631-1 W_k
//! weighted), `travel_max_m`, `travel_rms_m`, `z_s_rms_m`, `z_s_max_m`,
//! `tire_load_rms_ratio` (RMS dynamic tire force / static load), `lift_off_fraction`.
//! With a `scale`, W_k is applied at full-car-equivalent frequencies (corners × λ_T in
//! bench time) and every metric is also reported at full scale as `NAME_full`.

use super::batch::{RunSummary, simulate_batch_weighted};
use super::iso2631::WkFilter;
use super::modal::modal_table;
use super::nonlinear::simulate;
use super::params::{Params, ParamsInput};
use super::similitude::{Factors, ScaleInput};
use super::spec::{Simulation, SimulationRequest};
use super::terms::Terms;
use super::validation::{Checker, ValidationError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::ControlFlow;

/// Most grid points of one sweep.
pub const MAX_POINTS: usize = 100_000;
/// Most point-samples (points × samples per run) of one sweep.
pub const MAX_WORK: f64 = 2e9;
/// Most points whose traces a sweep may store as runs.
pub const MAX_TRACES: usize = 20;
/// Points per batch between progress reports.
const CHUNK: usize = 2048;

/// Spacing of a range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    #[default]
    Linear,
    Log,
}

/// The values of one varied parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum Vary {
    List(Vec<f64>),
    Range {
        from: f64,
        to: f64,
        steps: usize,
        #[serde(default)]
        scale: Spacing,
    },
}

/// A metric a sweep reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    BodyFHz,
    BodyZeta,
    WheelHopFHz,
    WheelHopZeta,
    ASRmsMS2,
    ASWkRmsMS2,
    TravelMaxM,
    TravelRmsM,
    ZSRmsM,
    ZSMaxM,
    TireLoadRmsRatio,
    LiftOffFraction,
}

impl Metric {
    pub const ALL: [Self; 12] = [
        Self::BodyFHz,
        Self::BodyZeta,
        Self::WheelHopFHz,
        Self::WheelHopZeta,
        Self::ASRmsMS2,
        Self::ASWkRmsMS2,
        Self::TravelMaxM,
        Self::TravelRmsM,
        Self::ZSRmsM,
        Self::ZSMaxM,
        Self::TireLoadRmsRatio,
        Self::LiftOffFraction,
    ];

    /// The column name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::BodyFHz => "body_f_hz",
            Self::BodyZeta => "body_zeta",
            Self::WheelHopFHz => "wheel_hop_f_hz",
            Self::WheelHopZeta => "wheel_hop_zeta",
            Self::ASRmsMS2 => "a_s_rms_m_s2",
            Self::ASWkRmsMS2 => "a_s_wk_rms_m_s2",
            Self::TravelMaxM => "travel_max_m",
            Self::TravelRmsM => "travel_rms_m",
            Self::ZSRmsM => "z_s_rms_m",
            Self::ZSMaxM => "z_s_max_m",
            Self::TireLoadRmsRatio => "tire_load_rms_ratio",
            Self::LiftOffFraction => "lift_off_fraction",
        }
    }

    fn is_modal(self) -> bool {
        matches!(
            self,
            Self::BodyFHz | Self::BodyZeta | Self::WheelHopFHz | Self::WheelHopZeta
        )
    }

    fn needs_simulation(self) -> bool {
        !self.is_modal()
    }

    fn of(self, summary: Option<&RunSummary>, modal: Option<&super::modal::ModalTable>) -> f64 {
        let s = |f: fn(&RunSummary) -> f64| summary.map_or(f64::NAN, f);
        let m = |f: fn(&super::modal::ModalTable) -> f64| modal.map_or(f64::NAN, f);
        match self {
            Self::BodyFHz => m(|t| t.body.f_natural_hz),
            Self::BodyZeta => m(|t| t.body.damping_ratio),
            Self::WheelHopFHz => m(|t| t.wheel_hop.f_natural_hz),
            Self::WheelHopZeta => m(|t| t.wheel_hop.damping_ratio),
            Self::ASRmsMS2 => s(|r| r.a_s_rms),
            Self::ASWkRmsMS2 => s(|r| r.a_s_wk_rms),
            Self::TravelMaxM => s(|r| r.travel_max_abs),
            Self::TravelRmsM => s(|r| r.travel_rms),
            Self::ZSRmsM => s(|r| r.z_s_rms),
            Self::ZSMaxM => s(|r| r.z_s_max_abs),
            Self::TireLoadRmsRatio => s(|r| r.tire_load_rms_ratio),
            Self::LiftOffFraction => s(|r| r.lift_off_fraction),
        }
    }
}

/// Parameters a sweep may vary.
pub const VARIABLE: [&str; 8] = ["m_s", "m_u", "k_s", "c_s", "k_t", "c_t", "f_c_s", "f_c_u"];

/// Body of `POST /api/v1/sweeps` and of a `quartercar sweep` spec file.
#[derive(Debug, Clone, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepRequest {
    /// The simulation every point starts from.
    pub base: SimulationRequest,
    /// Per parameter (`m_s m_u k_s c_s k_t c_t f_c_s f_c_u`): a list of values or a range.
    #[schema(value_type = Object)]
    pub vary: BTreeMap<String, Vary>,
    /// Metrics to report (default all).
    #[serde(default)]
    pub metrics: Option<Vec<Metric>>,
    /// Report at full-car scale too, with W_k at full-car frequencies.
    #[serde(default)]
    pub scale: Option<ScaleInput>,
    /// Indices of points whose full traces are stored as runs.
    #[serde(default)]
    pub store_traces: Vec<usize>,
}

/// A validated sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    pub base: Simulation,
    /// Varied parameters and their values, in enumeration order.
    pub axes: Vec<(String, Vec<f64>)>,
    pub metrics: Vec<Metric>,
    pub factors: Option<Factors>,
    pub traces: Vec<usize>,
    pub points: usize,
}

fn values_of(vary: &Vary, pointer: &str, check: &mut Checker) -> Vec<f64> {
    match vary {
        Vary::List(v) => {
            if v.is_empty() || v.len() > MAX_POINTS {
                check.push(pointer, format!("list 1 to {MAX_POINTS} values"));
            }
            v.clone()
        }
        Vary::Range {
            from,
            to,
            steps,
            scale,
        } => {
            if *steps < 1 || *steps > MAX_POINTS {
                check.push(
                    format!("{pointer}/steps"),
                    format!("must be 1 to {MAX_POINTS}"),
                );
                return Vec::new();
            }
            check.finite(&format!("{pointer}/from"), *from);
            check.finite(&format!("{pointer}/to"), *to);
            if *scale == Spacing::Log && !(*from > 0.0 && *to > 0.0) {
                check.push(pointer.to_string(), "a log range needs from > 0 and to > 0");
                return Vec::new();
            }
            let n = *steps;
            (0..n)
                .map(|i| {
                    // Both ends exactly as given.
                    if i == 0 {
                        return *from;
                    }
                    if i == n - 1 {
                        return *to;
                    }
                    let s = i as f64 / (n - 1) as f64;
                    match scale {
                        Spacing::Linear => from + (to - from) * s,
                        Spacing::Log => (from.ln() + (to.ln() - from.ln()) * s).exp(),
                    }
                })
                .collect()
        }
    }
}

fn set(p: &mut ParamsInput, name: &str, v: f64) {
    match name {
        "m_s" => p.m_s = v,
        "m_u" => p.m_u = v,
        "k_s" => p.k_s = v,
        "c_s" => p.c_s = v,
        "k_t" => p.k_t = v,
        "c_t" => p.c_t = v,
        "f_c_s" => p.f_c_s = v,
        _ => p.f_c_u = v,
    }
}

fn get(p: &ParamsInput, name: &str) -> f64 {
    match name {
        "m_s" => p.m_s,
        "m_u" => p.m_u,
        "k_s" => p.k_s,
        "c_s" => p.c_s,
        "k_t" => p.k_t,
        "c_t" => p.c_t,
        "f_c_s" => p.f_c_s,
        _ => p.f_c_u,
    }
}

impl SweepRequest {
    /// Validates the base, every axis value (each checked as the parameter it sets), the
    /// grid size and the trace indices.
    ///
    /// # Errors
    /// Every invalid field, pointers relative to the body; a grid above the caps at `/vary`.
    pub fn validate(self, max_samples: usize) -> Result<SweepSpec, ValidationError> {
        let mut check = Checker::new();
        let base_input = self.base.params;
        let base = match self.base.validate(max_samples) {
            Ok(b) => Some(b),
            Err(e) => {
                for f in e.errors {
                    check.push(format!("/base{}", f.pointer), f.message);
                }
                None
            }
        };
        if self.vary.is_empty() {
            check.push("/vary", "vary at least one parameter");
        }
        let mut axes = Vec::new();
        for (name, vary) in &self.vary {
            let pointer = format!("/vary/{}", name.replace('~', "~0").replace('/', "~1"));
            if !VARIABLE.contains(&name.as_str()) {
                check.push(
                    pointer,
                    format!("parameters that can vary: {}", VARIABLE.join(", ")),
                );
                continue;
            }
            let values = values_of(vary, &pointer, &mut check);
            for (i, v) in values.iter().enumerate() {
                let mut p = base_input;
                set(&mut p, name, *v);
                let mut one = Checker::new();
                p.check_into("", &mut one);
                if let Err(e) = one.finish(())
                    && let Some(f) = e
                        .errors
                        .into_iter()
                        .find(|f| f.pointer == format!("/{name}"))
                {
                    check.push(format!("{pointer}/{i}"), f.message);
                }
            }
            axes.push((name.clone(), values));
        }
        let points = axes
            .iter()
            .try_fold(1usize, |acc, (_, v)| acc.checked_mul(v.len().max(1)))
            .unwrap_or(usize::MAX);
        if points > MAX_POINTS {
            check.push(
                "/vary",
                format!("the grid has {points} points; at most {MAX_POINTS} are allowed"),
            );
        } else if let Some(b) = &base
            && points as f64 * b.spec.n_samples as f64 > MAX_WORK
        {
            check.push(
                "/vary",
                format!(
                    "{points} points × {} samples is above the {MAX_WORK:e} point-samples allowed: shorten the run or the grid",
                    b.spec.n_samples
                ),
            );
        }
        if let Some(scale) = &self.scale {
            scale.check_into("/scale", &mut check);
        }
        if self.store_traces.len() > MAX_TRACES {
            check.push("/store_traces", format!("at most {MAX_TRACES} traces"));
        }
        for (i, t) in self.store_traces.iter().enumerate() {
            if *t >= points {
                check.push(
                    format!("/store_traces/{i}"),
                    format!("the grid has {points} points"),
                );
            }
        }
        let metrics = self.metrics.unwrap_or_else(|| Metric::ALL.to_vec());
        if metrics.is_empty() {
            check.push("/metrics", "ask for at least one metric");
        }
        let Some(base) = base else {
            return Err(check.finish(()).unwrap_err());
        };
        check.finish(SweepSpec {
            base,
            axes,
            metrics,
            factors: self.scale.map(|s| s.factors()),
            traces: self.store_traces,
            points,
        })
    }
}

impl SweepSpec {
    /// The parameter input of grid point `index`.
    #[must_use]
    pub fn point(&self, index: usize) -> ParamsInput {
        let mut p = ParamsInput::from_parts(self.base.spec.params, self.base.terms);
        let mut rest = index;
        for (name, values) in self.axes.iter().rev() {
            set(&mut p, name, values[rest % values.len()]);
            rest /= values.len();
        }
        p
    }

    /// The W_k filter of the sweep: at full-car frequencies when scaled.
    #[must_use]
    pub fn weighting(&self) -> WkFilter {
        WkFilter::new(
            self.base.spec.step_s(),
            self.factors.map_or(1.0, |f| f.time),
        )
    }

    /// The simulation of point `index` (for stored traces).
    #[must_use]
    pub fn point_simulation(&self, index: usize) -> Simulation {
        let p = self.point(index);
        let mut sim = self.base.clone();
        // Every axis value was validated as the parameter it sets.
        if let Ok(params) = p.validate("") {
            sim.spec.params = params;
        }
        sim.terms = p.terms();
        sim
    }
}

/// A sweep's table: named columns, one value per point.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    pub columns: Vec<(String, Vec<f64>)>,
}

/// Runs the sweep on `threads` threads. `control` is called with the fraction done
/// between chunks of points and may stop it (then `None`).
#[must_use]
pub fn run_sweep(
    spec: &SweepSpec,
    threads: usize,
    control: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Option<SweepTable> {
    let inputs: Vec<ParamsInput> = (0..spec.points).map(|i| spec.point(i)).collect();
    let params: Vec<Params> = inputs
        .iter()
        .map(|p| p.validate("").unwrap_or(spec.base.spec.params))
        .collect();
    let need_sim = spec.metrics.iter().any(|m| m.needs_simulation());
    let need_modal = spec.metrics.iter().any(|m| m.is_modal());
    let wk = spec.weighting();
    let mut summaries: Vec<Option<RunSummary>> = vec![None; spec.points];
    if need_sim {
        let sim = &spec.base.spec;
        let linear = inputs.iter().all(|p| p.terms().is_linear());
        let z_r = linear.then(|| sim.excitation.sample(&sim.grid()));
        for start in (0..spec.points).step_by(CHUNK) {
            if control(start as f64 / spec.points as f64).is_break() {
                return None;
            }
            let end = (start + CHUNK).min(spec.points);
            let part: Vec<Option<RunSummary>> = match &z_r {
                Some(z_r) => simulate_batch_weighted(
                    &params[start..end],
                    sim.step_s(),
                    sim.initial,
                    z_r,
                    threads,
                    &wk,
                )
                .into_iter()
                .map(Some)
                .collect(),
                None => {
                    nonlinear_points(spec, &params[start..end], &inputs[start..end], &wk, threads)
                }
            };
            summaries[start..end].copy_from_slice(&part);
        }
    }
    let modal: Vec<Option<_>> = if need_modal {
        modal_tables(&params, threads)
    } else {
        vec![None; params.len()]
    };
    let mut columns: Vec<(String, Vec<f64>)> = spec
        .axes
        .iter()
        .map(|(name, _)| (name.clone(), inputs.iter().map(|p| get(p, name)).collect()))
        .collect();
    for m in &spec.metrics {
        let values: Vec<f64> = summaries
            .iter()
            .zip(&modal)
            .map(|(s, t)| m.of(s.as_ref(), t.as_ref()))
            .collect();
        if let Some(f) = spec.factors
            && let Some(factor) = f.metric(m.name())
        {
            let full = values.iter().map(|v| v * factor).collect();
            columns.push((m.name().to_string(), values));
            columns.push((format!("{}_full", m.name()), full));
        } else {
            columns.push((m.name().to_string(), values));
        }
    }
    let _ = control(1.0);
    Some(SweepTable { columns })
}

/// The modal tables of `params`, spread over `threads` threads.
fn modal_tables(params: &[Params], threads: usize) -> Vec<Option<super::modal::ModalTable>> {
    let per = params.len().div_ceil(threads.max(1)).max(1);
    std::thread::scope(|scope| {
        let handles: Vec<_> = params
            .chunks(per)
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|p| Some(modal_table(p)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    })
}

/// Summaries of nonlinear points, spread over `threads` threads (`None` where the
/// integrator gave up).
fn nonlinear_points(
    spec: &SweepSpec,
    params: &[Params],
    inputs: &[ParamsInput],
    wk: &WkFilter,
    threads: usize,
) -> Vec<Option<RunSummary>> {
    let per = params.len().div_ceil(threads.max(1)).max(1);
    std::thread::scope(|scope| {
        let handles: Vec<_> = params
            .chunks(per)
            .zip(inputs.chunks(per))
            .map(|(ps, is)| {
                scope.spawn(move || {
                    ps.iter()
                        .zip(is)
                        .map(|(p, i)| {
                            let mut sim = spec.base.spec.clone();
                            sim.params = *p;
                            let terms: Terms = i.terms();
                            simulate(&sim, &terms, &mut |_| ControlFlow::Continue(()))
                                .ok()
                                .map(|series| RunSummary::of_series(&series, wk))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    })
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

    fn go(_: f64) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }

    #[test]
    fn a_log_range_includes_both_ends_and_the_grid_is_row_major() {
        let spec = request(
            json!({"k_s": {"from": 100, "to": 1000, "steps": 3, "scale": "log"}, "c_s": [4, 8]}),
        )
        .validate(1 << 20)
        .unwrap();
        assert_eq!(spec.points, 6);
        // Names in order: c_s then k_s; k_s changes fastest.
        let ks: Vec<f64> = (0..6).map(|i| spec.point(i).k_s).collect();
        assert!((ks[1] - 316.227_766_016_837_9).abs() < 1e-9);
        assert_eq!((ks[0], ks[2], ks[3]), (100.0, 1000.0, 100.0));
        assert_eq!((spec.point(0).c_s, spec.point(3).c_s), (4.0, 8.0));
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
    fn every_point_equals_its_own_single_run_and_its_modal_table() {
        let spec = request(json!({"k_s": [150, 300], "c_s": [3, 12]}))
            .validate(1 << 20)
            .unwrap();
        let table = run_sweep(&spec, 2, &mut go).unwrap();
        let col = |n: &str| &table.columns.iter().find(|(c, _)| c == n).unwrap().1;
        for i in 0..spec.points {
            let sim = spec.point_simulation(i);
            let series = crate::model::linear::simulate_all(&sim.spec);
            let reference = RunSummary::of_series(&series, &spec.weighting());
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
            assert!(close(col("a_s_rms_m_s2")[i], reference.a_s_rms));
            assert!(close(col("a_s_wk_rms_m_s2")[i], reference.a_s_wk_rms));
            assert!(close(col("travel_max_m")[i], reference.travel_max_abs));
            let modal = modal_table(&sim.spec.params);
            assert_eq!(col("body_f_hz")[i], modal.body.f_natural_hz);
        }
    }

    #[test]
    fn nonlinear_points_use_the_integrator_and_scaled_sweeps_add_full_scale_columns() {
        let mut r = request(json!({"f_c_s": [0.0, 0.5]}));
        r.base.params.lift_off = true;
        r.scale = Some(ScaleInput {
            length_scale: 10.0,
            time_scaling: super::super::similitude::TimeScaling::Froude,
            mass_scale: None,
        });
        let spec = r.validate(1 << 20).unwrap();
        let table = run_sweep(&spec, 2, &mut go).unwrap();
        let col = |n: &str| &table.columns.iter().find(|(c, _)| c == n).unwrap().1;
        // Friction lowers the body's RMS travel.
        assert!(col("travel_rms_m")[1] < col("travel_rms_m")[0]);
        let f = spec.factors.unwrap();
        assert!((col("body_f_hz_full")[0] - col("body_f_hz")[0] * f.frequency).abs() < 1e-12);
        assert!((col("travel_max_m_full")[0] - 10.0 * col("travel_max_m")[0]).abs() < 1e-12);
    }
}
