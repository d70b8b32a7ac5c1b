//! The engine benchmarks behind `quartercar bench` (and `benches/engine.rs`).
//!
//! Each case is timed several times and the median kept; figures are samples per second
//! (for a sweep, samples of all runs together). Nothing here asserts a speed: benchmarks
//! measure, tests check correctness.

use crate::analysis::identify::{Track, fit_staged};
use crate::model::batch::simulate_batch;
use crate::model::budget::Meter;
use crate::model::engine;
use crate::model::excitation::{Excitation, Harmonic};
use crate::model::excitation::{Lift, Release};
use crate::model::linear::simulate_all;
use crate::model::params::ParamSet;
use crate::model::params::Params;
use crate::model::spec::{SimSpec, sample_count};
use crate::model::sweep::{Spacing, Vary, run_sweep};
use crate::model::terms::Terms;
use crate::wire::fit::FitRequest;
use crate::wire::simulation::SimulationRequest;
use crate::wire::sweep::SweepRequest;
use serde::Serialize;
use std::ops::ControlFlow;

mod reference;
pub use reference::{Cpu, EngineRatio, reference_propagate, run_reference_cases};
use std::time::{Duration, Instant};

/// One benchmark result.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    pub name: String,
    /// Samples produced per repetition.
    pub samples: u64,
    /// Median wall time of one repetition [s].
    pub seconds: f64,
    pub samples_per_s: f64,
}

/// The harmonic run of the single-run cases: Table 1, 0.01 m at 2.9 Hz, 10 s.
#[must_use]
pub fn harmonic_spec(sample_rate_hz: f64) -> SimSpec {
    SimSpec {
        params: Params::TABLE1,
        excitation: Excitation::Harmonic(Harmonic {
            amplitude_m: 0.01,
            frequency_hz: 2.9,
            phase_deg: 0.0,
        }),
        initial: [0.0; 4],
        duration_s: 10.0,
        sample_rate_hz,
        n_samples: sample_count(10.0, sample_rate_hz).unwrap_or(2),
    }
}

/// The 1 000 parameter sets of the sweep case: 40 values of k_s in 100–1000 N/m times 25
/// values of c_s in 2–40 N·s/m, the rest as Table 1.
#[must_use]
pub fn sweep_params() -> Vec<Params> {
    let mut out = Vec::with_capacity(1000);
    for i in 0..40 {
        for j in 0..25 {
            out.push(Params {
                k_s: 100.0 + 900.0 * f64::from(i) / 39.0,
                c_s: 2.0 + 38.0 * f64::from(j) / 24.0,
                ..Params::TABLE1
            });
        }
    }
    out
}

/// Times `f` until at least `budget` has passed (at least 5, at most 200 repetitions) and
/// returns the median.
pub fn median_time(budget: Duration, mut f: impl FnMut()) -> Duration {
    f(); // warm-up
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 5 || (start.elapsed() < budget && times.len() < 200) {
        let t = Instant::now();
        f();
        times.push(t.elapsed());
    }
    times.sort();
    times[times.len() / 2]
}

fn result(name: &str, samples: u64, time: Duration) -> CaseResult {
    let seconds = time.as_secs_f64();
    CaseResult {
        name: name.to_string(),
        samples,
        seconds,
        samples_per_s: samples as f64 / seconds,
    }
}

/// Runs every engine case with `threads` threads for the sweep.
#[must_use]
pub fn run_engine_cases(threads: usize, budget: Duration) -> Vec<CaseResult> {
    let mut out = Vec::new();
    for (name, rate) in [
        ("linear_single_10k", 1000.0),
        ("linear_single_1m", 100_000.0),
    ] {
        let spec = harmonic_spec(rate);
        let time = median_time(budget, || {
            std::hint::black_box(simulate_all(std::hint::black_box(&spec)));
        });
        out.push(result(name, spec.n_samples as u64, time));
    }
    let spec = harmonic_spec(1000.0);
    let params = sweep_params();
    let z_r = spec.excitation.sample(&spec.grid());
    let time = median_time(budget, || {
        std::hint::black_box(simulate_batch(
            &params,
            spec.step_s(),
            [0.0; 4],
            &z_r,
            threads,
        ));
    });
    out.push(result(
        "linear_sweep_1000",
        (params.len() * spec.n_samples) as u64,
        time,
    ));
    out.extend(issue5_cases(threads, budget));
    out
}

/// The nonlinear run of `nonlinear_single_10k`: the harmonic case with 0.3 N of friction
/// on the body and tire lift-off.
#[must_use]
pub fn nonlinear_terms() -> Terms {
    Terms {
        f_c_s: 0.3,
        lift_off: true,
        ..Terms::NONE
    }
}

/// The sweep of `sweep_10000`: 100 × 100 values of k_s (100–1000 N/m, log) and c_s
/// (2–40 N·s/m) on the 10 s, 1 kHz harmonic run, every metric.
#[must_use]
pub fn sweep_10000_request() -> SweepRequest {
    let base = SimulationRequest {
        name: None,
        params: ParamSet::from(Params::TABLE1),
        excitation: serde_json::json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9}),
        initial: None,
        duration_s: 10.0,
        sample_rate_hz: 1000.0,
        tags: std::collections::BTreeMap::new(),
        notes: None,
    };
    SweepRequest {
        base,
        vary: [
            (
                "k_s".to_string(),
                Vary::Range {
                    from: 100.0,
                    to: 1000.0,
                    steps: 100,
                    scale: Spacing::Log,
                },
            ),
            (
                "c_s".to_string(),
                Vary::Range {
                    from: 2.0,
                    to: 40.0,
                    steps: 100,
                    scale: Spacing::Linear,
                },
            ),
        ]
        .into_iter()
        .collect(),
        metrics: None,
        scale: None,
        store_traces: Vec::new(),
    }
}

/// A 5 s, 60 fps release track of the Table 1 bench (0.05 m, released at 0.2 s, rest at
/// 0.37 m) with `f_c_s` of friction and 0.7 mm of seeded Gaussian noise.
#[must_use]
pub fn release_track(f_c_s: f64) -> (Vec<f64>, Vec<f64>) {
    use rand_core::{RngCore, SeedableRng};
    let excitation = Excitation::Release(Release {
        from_height_m: None,
        rest_height_m: None,
        displacement_m: Some(0.05),
        lift: Lift::Bench,
    });
    let initial = excitation
        .initial_state(&Params::TABLE1)
        .unwrap_or([0.0; 4]);
    let spec = SimSpec {
        params: Params::TABLE1,
        excitation,
        initial,
        duration_s: 4.8,
        sample_rate_hz: 960.0,
        n_samples: 4609,
    };
    let terms = Terms {
        f_c_s,
        ..Terms::NONE
    };
    let z = engine::simulate(&spec, &terms, &Meter::unlimited(), &mut |_| {
        ControlFlow::Continue(())
    })
    .map(|s| s.z_s)
    .unwrap_or_default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let t: Vec<f64> = (0..=300).map(|k| f64::from(k) / 60.0).collect();
    let track = t
        .iter()
        .map(|t| {
            let k = (((t - 0.2) * 960.0).round().max(0.0) as usize).min(z.len().saturating_sub(1));
            let (a, b) = (uniform().max(1e-300), uniform());
            let noise = 0.7e-3 * (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos();
            0.37 + z.get(k).copied().unwrap_or(0.0) + noise
        })
        .collect();
    (t, track)
}

/// The fit of the `fit_5s` cases: Table 1 masses and tire, k_s 150 and c_s 5 to start.
#[must_use]
pub fn fit_request(free: &[&str]) -> FitRequest {
    serde_json::from_value(serde_json::json!({
        "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 150, "c_s": 5, "k_t": 10000},
        "free": free,
        "compare_models": false
    }))
    .unwrap_or_else(|e| unreachable!("a fixed request: {e}"))
}

fn issue5_cases(threads: usize, budget: Duration) -> Vec<CaseResult> {
    let mut out = Vec::new();
    let spec = harmonic_spec(1000.0);
    let terms = nonlinear_terms();
    let time = median_time(budget, || {
        std::hint::black_box(
            engine::simulate(&spec, &terms, &Meter::unlimited(), &mut |_| {
                ControlFlow::Continue(())
            })
            .ok(),
        );
    });
    out.push(result("nonlinear_single_10k", spec.n_samples as u64, time));
    if let Ok(sweep) = sweep_10000_request().validate(usize::MAX) {
        let time = median_time(budget, || {
            std::hint::black_box(
                run_sweep(&sweep, threads, &Meter::unlimited(), &|_| {
                    ControlFlow::Continue(())
                })
                .ok(),
            );
        });
        out.push(result(
            "sweep_10000",
            (sweep.points * sweep.base.spec.n_samples) as u64,
            time,
        ));
    }
    for (name, f_c_s, free) in [
        ("fit_5s", 0.0, &["k_s", "c_s", "offset", "t0", "z0"][..]),
        (
            "fit_5s_friction",
            0.4,
            &["k_s", "c_s", "f_c_s", "offset", "t0", "z0"][..],
        ),
    ] {
        let (t, z) = release_track(f_c_s);
        let track = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let Ok(fit_spec) = fit_request(free).validate(&track) else {
            continue;
        };
        let time = median_time(budget, || {
            std::hint::black_box(
                fit_staged(track, &fit_spec, &Meter::unlimited(), &|_| {
                    ControlFlow::Continue(())
                })
                .ok(),
            );
        });
        out.push(result(name, t.len() as u64, time));
    }
    out
}

/// A Tracker 6.x Tab export (formatted, CRLF) of `rows` frames at 60 fps, columns t x y vy:
/// a free decay restarted every 3 s.
#[must_use]
pub fn tracker_export(rows: usize) -> Vec<u8> {
    use std::fmt::Write as _;
    let mut s = String::with_capacity(rows * 32);
    s.push_str("\tmass A\t\t\t\r\nt\tx\ty\tvy\t\r\n");
    for n in 0..rows {
        let t = n as f64 / 60.0;
        let phase = std::f64::consts::TAU * 1.665 * t;
        let y = 0.37 + 0.18 * (-2.1 * (t % 3.0)).exp() * phase.cos();
        let _ = write!(
            s,
            "{t:.3}\t{:.4}\t{y:.4}\t{:.4}\r\n",
            0.1,
            -0.5 * phase.sin()
        );
    }
    s.into_bytes()
}

/// The class of `class_summary_30x20`: `teams` teams × `runs` free-test experiments each,
/// half on a 200 N/m and half on a 400 N/m spring, with scattered measured values.
#[must_use]
pub fn synthetic_class(teams: usize, runs: usize) -> Vec<crate::class::ClassRun> {
    use crate::analysis::TestKind;
    use crate::class::summary::{ClassRun, Condition, Measured, ModelValues, Origin};
    let mut out = Vec::with_capacity(teams * runs);
    for team in 0..teams {
        for k in 0..runs {
            let k_s = if k % 2 == 0 { 200.0 } else { 400.0 };
            let params = Params {
                k_s,
                ..Params::TABLE1
            };
            let model = ModelValues::of(&params, None);
            let scatter = 0.01 * ((team * 7 + k * 3) % 11) as f64 - 0.05;
            out.push(ClassRun {
                id: format!("{team:02}-{k:02}"),
                name: format!("release {k}"),
                team: format!("team {team:02}"),
                author: None,
                origin: Origin::Experiment,
                condition: Condition {
                    test: TestKind::Free,
                    k_s_n_m: Some(k_s),
                    load_kg: None,
                    rpm: None,
                },
                params: Some(params),
                measured: Measured {
                    frequency_hz: Some(model.frequency_hz * (1.0 + scatter)),
                    damping_ratio: Some(model.damping_ratio * (1.0 - scatter)),
                    ..Measured::default()
                },
                model: Some(model),
                fitted: None,
            });
        }
    }
    out
}

/// The class view's case: the summary of 30 teams × 20 runs (samples = runs).
#[must_use]
pub fn run_class_cases(budget: Duration) -> Vec<CaseResult> {
    let runs = synthetic_class(30, 20);
    let time = median_time(budget, || {
        std::hint::black_box(crate::class::summarise(std::hint::black_box(&runs)));
    });
    vec![result("class_summary_30x20", runs.len() as u64, time)]
}

/// Ingest and analysis cases: parsing a 200 000-row, 4-column Tracker export, and the
/// displacement analysis of a 10 000-sample free decay (10 s at 1 kHz).
#[must_use]
pub fn run_ingest_cases(budget: Duration) -> Vec<CaseResult> {
    use crate::analysis::{AnalysisContext, analyse_displacement};
    use crate::ingest::{ParseOptions, parse_tracker};
    let rows = 200_000;
    let file = tracker_export(rows);
    let options = ParseOptions::default();
    let parse = median_time(budget, || {
        std::hint::black_box(parse_tracker(std::hint::black_box(&file), &options).ok());
    });
    let t: Vec<f64> = (0..10_000).map(|k| f64::from(k) / 1000.0).collect();
    let z: Vec<f64> = t
        .iter()
        .map(|t| 0.37 + 0.18 * (-2.14 * t).exp() * (std::f64::consts::TAU * 1.665 * t).cos())
        .collect();
    let ctx = AnalysisContext::free();
    let analyse = median_time(budget, || {
        std::hint::black_box(analyse_displacement(&t, &z, &ctx).ok());
    });
    vec![
        result("ingest_parse_200k", rows as u64, parse),
        result("analysis_free_10k", t.len() as u64, analyse),
    ]
}
