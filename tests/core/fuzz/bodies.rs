//! Every JSON request body a lab script can send, read as the API reads it
//! (`wire::parse_json`) and validated as its handler validates it: simulations, sweeps
//! (with their `vary` grids), fits, modal, design, scale, compare, the experiment
//! metadata, and the small bodies of sessions, tokens and courses.
//!
//! Inputs are arbitrary JSON documents over the wire's field names, valid examples with
//! fields dropped, retyped or set to extreme values (1e308, −0, 0, 5e-324, 2⁶⁴, arrays of
//! thousands), bodies whose text was damaged, and documents nested past serde_json's
//! depth limit. Nothing may panic; a refusal carries a JSON pointer into the body that was
//! sent; an accepted body is finite and inside every bound its documentation states; and
//! a sweep grid above the cap is refused before its values are made.

use super::support::{body, check_invalid, check_json_error, config, nested, points_into};
use crate::alloc::allocated_by;
use proptest::prelude::*;
use quartercar::access::Scopes;
use quartercar::analysis::identify::Track;
use quartercar::api::courses::{BenchTokenRequest, ReleaseRequest};
use quartercar::api::session::{LoginRequest, PasswordRequest, TokenRequest};
use quartercar::ingest::{Limits, parse_tracker};
use quartercar::model::excitation::{Excitation, MAX_DISPLACEMENT_M, MAX_PROFILE_POINTS};
use quartercar::model::limits::{MASS_RANGE_KG, MAX_DAMPING_N_S_M, STIFFNESS_RANGE_N_M};
use quartercar::model::params::Params;
use quartercar::model::response::MAX_POINTS as MAX_RESPONSE_POINTS;
use quartercar::model::spec::{
    DEFAULT_MAX_SAMPLES, MAX_NAME_CHARS, MAX_NOTES_CHARS, MAX_TAGS, RunMeta, Simulation,
    sample_count,
};
use quartercar::model::sweep::{MAX_POINTS, MAX_TRACES, MAX_WORK, Metric, VARIABLE};
use quartercar::model::terms::{MAX_FRICTION_N, Terms};
use quartercar::model::validation::ValidationError;
use quartercar::wire::compare::{
    CompareRequest, CompareSpec, MAX_POINTS as MAX_COMPARE_POINTS, MAX_RUNS,
};
use quartercar::wire::experiment::{ExperimentMetadata, MAX_FPS, MAX_LOAD_KG, MAX_LOBES, MAX_RPM};
use quartercar::wire::fit::{FitRequest, MAX_FREE};
use quartercar::wire::model::{DesignRequest, MAX_TARGET_ZETA, ModalRequest, ScaleRequest};
use quartercar::wire::simulation::SimulationRequest;
use quartercar::wire::sweep::SweepRequest;
use quartercar::wire::{JsonError, WireError, parse_json};
use serde::de::DeserializeOwned;
use serde_json::{Value, json};

// ---------------------------------------------------------------------------------------
// Valid examples, the seeds of the mutations.

fn table1() -> Value {
    json!({"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000})
}

fn excitations() -> Vec<Value> {
    vec![
        json!({"kind": "none"}),
        json!({"kind": "release", "displacement_m": 0.18}),
        json!({"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37, "lift": "bench"}),
        json!({"kind": "step", "amplitude_m": 0.01, "t0_s": 0.1}),
        json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9, "phase_deg": 30}),
        json!({"kind": "cam", "rpm": 120, "lift_m": 0.01, "lobes": 2}),
        json!({"kind": "chirp", "amplitude_m": 0.005, "f_start_hz": 0.5, "f_end_hz": 20, "sweep": "log"}),
        json!({"kind": "bump", "height_m": 0.01, "length_m": 0.5, "speed_m_s": 2, "t0_s": 0.2}),
        json!({"kind": "road", "class": "C", "speed_m_s": 10, "seed": 7, "length_scale": 0.1}),
        json!({"kind": "profile", "t_s": [0, 0.5, 1, 1.5], "z_r_m": [0, 0.01, 0.01, 0]}),
    ]
}

fn simulations() -> Vec<Value> {
    let mut out: Vec<Value> = excitations()
        .into_iter()
        .map(|e| {
            let mut body = json!({"params": table1(), "excitation": e,
                "duration_s": 2, "sample_rate_hz": 500});
            if body["excitation"]["kind"] == "none" {
                body["initial"] = json!({"z_s": 0.01, "v_u": 0.1});
            }
            if body["excitation"]["lift"] == "bench" {
                body["params"]["lift_off"] = json!(true);
            }
            body
        })
        .collect();
    out.push(json!({
        "name": "run 1", "notes": "bench 3", "tags": {"group": "3", "load_kg": "2"},
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000, "c_t": 1,
            "f_c_s": 0.2, "f_c_u": 0.1, "lift_off": true,
            "bump_stop": {"compression_m": 0.02, "extension_m": 0.03, "k_n_m": 50000}},
        "excitation": {"kind": "step", "amplitude_m": 0.01},
        "duration_s": 1, "sample_rate_hz": 1000
    }));
    out
}

fn sweeps() -> Vec<Value> {
    let base = json!({"params": table1(), "excitation": {"kind": "harmonic",
        "amplitude_m": 0.01, "frequency_hz": 2.9}, "duration_s": 2, "sample_rate_hz": 500});
    vec![
        json!({"base": base, "vary": {"k_s": [100, 200, 300], "c_s": [4, 8]}}),
        json!({"base": base, "vary": {"k_s": {"from": 100, "to": 1000, "steps": 5, "scale": "log"}},
            "metrics": ["body_f_hz", "travel_rms_m"], "store_traces": [0, 4]}),
        json!({"base": base, "vary": {"m_s": {"from": 1, "to": 3, "steps": 3}, "f_c_s": [0, 0.5]},
            "scale": {"length_scale": 10, "time_scaling": "froude"}}),
    ]
}

fn fits() -> Vec<Value> {
    vec![
        json!({"experiment": "r1", "model": table1(), "free": ["k_s", "c_s", "offset"]}),
        json!({"experiment": "r1", "channels": ["z_s", "z_u"], "model": table1(),
            "free": ["k_s", "c_s", "k_t", "z0", "t0"],
            "bounds": {"k_s": [50, 500], "c_s": [0, 40], "t0": [-1, 1]},
            "start": {"offset": 0.37, "t0": 0.3}, "compare_models": false}),
        json!({"experiment": "r1", "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8,
            "k_t": 10000, "lift_off": true}, "free": ["c_s", "f_c_s"],
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2}}),
        json!({"experiment": "r1", "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8,
            "k_t": 10000, "lift_off": true}, "free": ["k_s"], "lift": "bench"}),
    ]
}

fn modals() -> Vec<Value> {
    vec![
        json!({"params": table1()}),
        json!({"params": table1(), "f_min_hz": 0.1, "f_max_hz": 50, "points": 200}),
    ]
}

fn designs() -> Vec<Value> {
    vec![
        json!({"m_s": 1.6, "m_u": 0.6, "k_t": 10000, "target_f_hz": 1.5, "target_zeta": 0.3}),
        json!({"m_s": 300, "m_u": 40, "k_t": 200000, "c_t": 10, "target_f_hz": 1.2, "target_zeta": 0.25}),
    ]
}

fn scales() -> Vec<Value> {
    vec![
        json!({"params": table1(), "scale": {"length_scale": 10}}),
        json!({"params": table1(), "direction": "to_model",
            "scale": {"length_scale": 4, "time_scaling": "frequency", "mass_scale": 100},
            "metrics": {"body_f_hz": 1.2, "travel_max_m": 0.01, "a_s_rms_m_s2": 0.3, "body_zeta": 0.3}}),
    ]
}

fn compares() -> Vec<Value> {
    vec![
        json!({"runs": ["a", "b"]}),
        json!({"runs": ["a", "b", "c"], "channel": "travel", "reference": "b", "align": "none", "points": 500}),
    ]
}

fn metadata() -> Vec<Value> {
    vec![
        json!({}),
        json!({"name": "run 1", "tags": {"group": "3"}, "test": "forced", "rpm": 90, "lobes": 2,
            "load_kg": 2, "params": table1(), "fps": 60, "units": "cm",
            "tracks": {"sprung": "body", "unsprung": "wheel"}, "copy": true, "force": false,
            "filename": "a.txt", "notes": "x"}),
        json!({"test": "free", "tracks": {"sprung": "mass A"}}),
    ]
}

// ---------------------------------------------------------------------------------------
// The checks of accepted values.

fn within(v: f64, (lo, hi): (f64, f64)) -> bool {
    v.is_finite() && v >= lo && v <= hi
}

/// Parameters inside the accepted ranges of `model::limits`.
fn check_params(p: &Params) {
    for m in [p.m_s, p.m_u] {
        assert!(within(m, MASS_RANGE_KG), "mass {m}: {p:?}");
    }
    for k in [p.k_s, p.k_t] {
        assert!(within(k, STIFFNESS_RANGE_N_M), "stiffness {k}: {p:?}");
    }
    for c in [p.c_s, p.c_t] {
        assert!(within(c, (0.0, MAX_DAMPING_N_S_M)), "damping {c}: {p:?}");
    }
}

fn check_terms(t: &Terms) {
    for f in [t.f_c_s, t.f_c_u] {
        assert!(within(f, (0.0, MAX_FRICTION_N)), "friction {f}");
    }
    if let Some(b) = t.bump_stop {
        assert!(
            b.compression_m > 0.0 && b.extension_m > 0.0 && within(b.compression_m, (0.0, 1e3))
        );
        assert!(within(b.k_n_m, STIFFNESS_RANGE_N_M));
    }
}

fn check_meta(m: &RunMeta) {
    let chars = m.name.chars().count();
    assert!(
        !m.name.trim().is_empty() && chars <= MAX_NAME_CHARS,
        "name {:?}",
        m.name
    );
    assert!(m.tags.len() <= MAX_TAGS);
    assert!(
        m.notes
            .as_ref()
            .is_none_or(|n| n.chars().count() <= MAX_NOTES_CHARS)
    );
}

/// An excitation as `check_into` documents it, for a grid at `rate` Hz.
fn check_excitation(e: &Excitation, rate: f64) {
    let d = |v: f64| within(v, (-MAX_DISPLACEMENT_M, MAX_DISPLACEMENT_M));
    let below_nyquist = |f: f64| f.is_finite() && f > 0.0 && f < rate / 2.0;
    match e {
        Excitation::None => {}
        Excitation::Release(r) => {
            let given = [r.from_height_m, r.rest_height_m, r.displacement_m];
            assert!(given.iter().flatten().all(|&v| d(v)), "{r:?}");
            assert!(
                r.displacement_m.is_some()
                    != (r.from_height_m.is_some() && r.rest_height_m.is_some())
            );
        }
        Excitation::Step(s) => assert!(d(s.amplitude_m) && s.t0_s.is_finite() && s.t0_s >= 0.0),
        Excitation::Harmonic(h) => {
            assert!(d(h.amplitude_m) && below_nyquist(h.frequency_hz) && h.phase_deg.is_finite());
        }
        Excitation::Cam(c) => {
            assert!(within(c.rpm, (f64::MIN_POSITIVE, 1e5)) && d(c.lift_m));
            assert!((1..=64).contains(&c.lobes));
            assert!(
                below_nyquist(c.rpm / 60.0 * f64::from(c.lobes)),
                "{c:?} at {rate} Hz"
            );
        }
        Excitation::Chirp(c) => {
            assert!(d(c.amplitude_m) && below_nyquist(c.f_start_hz) && below_nyquist(c.f_end_hz));
        }
        Excitation::Bump(b) => {
            assert!(d(b.height_m) && within(b.length_m, (1e-6, 1e6)));
            assert!(within(b.speed_m_s, (1e-6, 1e4)) && b.t0_s.is_finite() && b.t0_s >= 0.0);
        }
        Excitation::Road(r) => {
            assert!(within(r.speed_m_s, (1e-3, 1e3)) && within(r.length_scale, (1e-3, 1e3)));
        }
        Excitation::Profile(p) => {
            assert_eq!(p.t_s.len(), p.z_r_m.len());
            assert!((2..=MAX_PROFILE_POINTS).contains(&p.t_s.len()));
            assert!(p.t_s.iter().all(|t| t.is_finite()));
            assert!(p.t_s.windows(2).all(|w| w[0] < w[1]));
            assert!(p.z_r_m.iter().all(|&z| d(z)));
        }
    }
}

fn check_simulation(s: &Simulation, max_samples: usize) {
    check_meta(&s.meta);
    let spec = &s.spec;
    check_params(&spec.params);
    check_terms(&s.terms);
    assert!(spec.duration_s.is_finite() && spec.duration_s > 0.0);
    assert!(spec.sample_rate_hz.is_finite() && spec.sample_rate_hz > 0.0);
    assert_eq!(
        Some(spec.n_samples),
        sample_count(spec.duration_s, spec.sample_rate_hz)
    );
    assert!((2..=max_samples).contains(&spec.n_samples));
    assert!(
        spec.initial.iter().all(|v| v.is_finite()),
        "{:?}",
        spec.initial
    );
    check_excitation(&spec.excitation, spec.sample_rate_hz);
}

// ---------------------------------------------------------------------------------------
// Reading and validating.

/// `body` read as `T`, its refusal checked; the document too when the text is JSON.
fn read<T: DeserializeOwned>(body: &[u8]) -> (Option<T>, Option<Value>) {
    let doc = serde_json::from_slice::<Value>(body).ok();
    match parse_json::<T>(body) {
        Ok(v) => (Some(v), doc),
        Err(e) => {
            check_json_error(body, doc.as_ref(), &e);
            (None, doc)
        }
    }
}

fn invalid(doc: Option<&Value>, e: &ValidationError) {
    if let Some(doc) = doc {
        check_invalid(doc, e);
    }
}

fn simulation(body: &[u8], small: bool) {
    let max = if small { 10_000 } else { DEFAULT_MAX_SAMPLES };
    if let (Some(r), doc) = read::<SimulationRequest>(body) {
        match r.validate(max) {
            Ok(s) => check_simulation(&s, max),
            Err(e) => invalid(doc.as_ref(), &e),
        }
    }
}

/// The grid size a sweep body declares before anything is checked: the product of its
/// list lengths and of its (usable) range steps.
fn declared_points(doc: &Value) -> Option<u128> {
    let vary = doc.get("vary")?.as_object()?;
    Some(vary.values().fold(1u128, |acc, axis| {
        let n = match axis {
            Value::Array(a) => a.len(),
            Value::Object(r) => r
                .get("steps")
                .and_then(Value::as_u64)
                .filter(|s| (1..=MAX_POINTS as u64).contains(s))
                .map_or(1, |s| s as usize),
            _ => 1,
        };
        acc.saturating_mul(n.max(1) as u128)
    }))
}

fn sweep(body: &[u8]) {
    let (Some(r), doc) = read::<SweepRequest>(body) else {
        return;
    };
    let (result, allocated) = allocated_by(|| r.validate(DEFAULT_MAX_SAMPLES));
    let declared = doc.as_ref().and_then(declared_points);
    match result {
        Ok(s) => {
            check_simulation(&s.base, DEFAULT_MAX_SAMPLES);
            let lengths: Vec<usize> = s.axes.iter().map(|(_, v)| v.len()).collect();
            assert_eq!(s.points, lengths.iter().product::<usize>());
            assert!((1..=MAX_POINTS).contains(&s.points));
            assert!(s.points as f64 * s.base.spec.n_samples as f64 <= MAX_WORK);
            assert!(s.traces.len() <= MAX_TRACES && s.traces.iter().all(|&t| t < s.points));
            assert!(!s.metrics.is_empty());
            let order: Vec<Metric> = Metric::ALL
                .into_iter()
                .filter(|m| s.metrics.contains(m))
                .collect();
            assert_eq!(s.metrics, order);
            for (name, values) in &s.axes {
                assert!(VARIABLE.contains(&name.as_str()), "{name}");
                assert!(!values.is_empty());
            }
            // Every axis value is valid as the parameter it sets (on the first point), and
            // so is the last point.
            let first = s.point(0);
            for (name, values) in &s.axes {
                for &v in values {
                    let mut p = first;
                    match name.as_str() {
                        "m_s" => p.m_s = v,
                        "m_u" => p.m_u = v,
                        "k_s" => p.k_s = v,
                        "c_s" => p.c_s = v,
                        "k_t" => p.k_t = v,
                        "c_t" => p.c_t = v,
                        "f_c_s" => p.f_c_s = v,
                        _ => p.f_c_u = v,
                    }
                    let params = p
                        .validate("")
                        .unwrap_or_else(|e| panic!("{name} = {v}: {e}"));
                    check_params(&params);
                }
            }
            let last = s.point(s.points - 1);
            check_params(&last.validate("").expect("the last point is valid"));
            check_terms(&last.terms());
            if let Some(f) = s.factors {
                assert!(
                    [f.length, f.mass, f.time, f.stiffness, f.damping, f.force]
                        .iter()
                        .all(|v| v.is_finite() && *v > 0.0)
                );
            }
        }
        Err(e) => {
            invalid(doc.as_ref(), &e);
            if declared.is_some_and(|n| n > MAX_POINTS as u128) {
                assert!(
                    e.errors.iter().any(|f| f.pointer == "/vary"),
                    "a grid of {declared:?} points not refused at /vary: {e}"
                );
                // Refused before its values are made: what the check allocates is
                // bounded by the body, not by the grid.
                assert!(
                    allocated <= 64 * body.len() + (1 << 16),
                    "{allocated} bytes allocated to refuse a grid of {declared:?} points from a body of {} bytes",
                    body.len()
                );
            }
        }
    }
}

/// A release track of 120 samples at 60 fps, with an unsprung track when `two`.
fn track(two: bool) -> (Vec<f64>, Vec<f64>, Option<Vec<f64>>) {
    let t: Vec<f64> = (0..120).map(|k| f64::from(k) / 60.0).collect();
    let z = |a: f64, rest: f64| -> Vec<f64> {
        t.iter()
            .map(|&t| {
                if t < 0.3 {
                    rest + a
                } else {
                    rest + a * (-3.0 * (t - 0.3)).exp() * (9.0 * (t - 0.3)).cos()
                }
            })
            .collect()
    };
    let z_u = two.then(|| z(0.003, 0.2));
    (t.clone(), z(0.05, 0.37), z_u)
}

fn fit(body: &[u8], two: bool) {
    let (Some(r), doc) = read::<FitRequest>(body) else {
        return;
    };
    let (t, z_s, z_u) = track(two);
    let track = Track {
        t: &t,
        z_s: &z_s,
        z_u: z_u.as_deref(),
    };
    match r.validate(&track) {
        Ok(s) => {
            assert!(
                !s.free.is_empty() && s.free.len() <= MAX_FREE + 1,
                "{:?}",
                s.free
            );
            for (i, p) in s.free.iter().enumerate() {
                assert!(!s.free[..i].contains(p), "{p:?} twice");
            }
            check_params(&s.params);
            check_terms(&s.terms);
            for v in [s.offset_m, s.offset_u_m, s.t0_s, s.z0_m] {
                assert!(v.is_finite(), "{s:?}");
            }
            let mut start = s.start();
            for (param, (lo, hi)) in &s.bounds {
                assert!(lo.is_finite() && hi.is_finite() && lo < hi);
                assert!(s.free.contains(param));
                let v = *start.slot(*param);
                assert!(
                    *lo <= v && v <= *hi,
                    "{param:?} starts at {v}, outside [{lo}, {hi}]"
                );
            }
            if let Some(e) = &s.excitation {
                check_excitation(e, 1000.0);
            }
        }
        Err(e) => invalid(doc.as_ref(), &e),
    }
}

fn modal(body: &[u8]) {
    let (Some(r), doc) = read::<ModalRequest>(body) else {
        return;
    };
    match <(Params, quartercar::model::response::FrequencyGrid)>::try_from(&r) {
        Ok((p, g)) => {
            check_params(&p);
            assert!(within(g.f_min_hz, (1e-6, 1e6)) && within(g.f_max_hz, (1e-6, 1e6)));
            assert!(g.f_min_hz < g.f_max_hz);
            assert!((2..=MAX_RESPONSE_POINTS).contains(&g.points));
            let f = g.frequencies();
            assert_eq!(f.len(), g.points);
            assert!(
                f.iter()
                    .all(|v| v.is_finite() && *v >= g.f_min_hz * (1.0 - 1e-12) && *v <= g.f_max_hz)
            );
            assert!(f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
            let answer = quartercar::service::model::modal(&p, &g);
            serde_json::to_string(&answer).expect("the answer serialises");
        }
        Err(e) => invalid(doc.as_ref(), &e),
    }
}

fn design(body: &[u8]) {
    let (Some(r), doc) = read::<DesignRequest>(body) else {
        return;
    };
    match quartercar::model::design::DesignTarget::try_from(&r) {
        Ok(t) => {
            // The suspension (k_s, c_s) is what the design finds; the rest is the request's.
            check_params(&t.base);
            assert!(within(t.f_hz, (1e-3, 1e3)));
            assert!(t.zeta > 0.0 && t.zeta <= MAX_TARGET_ZETA);
            if let Ok(d) = quartercar::service::model::design_suspension(&t) {
                assert!(
                    d.params.k_s.is_finite() && d.params.c_s.is_finite(),
                    "{:?}",
                    d.params
                );
            }
        }
        Err(e) => invalid(doc.as_ref(), &e),
    }
}

fn scale(body: &[u8]) {
    let (Some(r), doc) = read::<ScaleRequest>(body) else {
        return;
    };
    match quartercar::model::similitude::Scaling::try_from(&r) {
        Ok(s) => {
            check_params(&s.params);
            check_terms(&s.terms);
            let f = &s.factors;
            assert!(
                [
                    f.length,
                    f.mass,
                    f.time,
                    f.stiffness,
                    f.damping,
                    f.force,
                    f.frequency,
                    f.acceleration
                ]
                .iter()
                .all(|v| v.is_finite() && *v > 0.0),
                "{f:?}"
            );
            assert!(s.metrics.values().all(|v| v.is_finite()));
            if let Ok(answer) = quartercar::service::model::scale(&s) {
                assert!(answer.metrics.values().all(|v| v.is_finite()));
                serde_json::to_string(&answer).expect("the answer serialises");
            }
        }
        Err(e) => invalid(doc.as_ref(), &e),
    }
}

/// The fields a compare refusal may name.
const COMPARE_FIELDS: [&str; 5] = ["runs", "channel", "reference", "align", "points"];

fn compare(body: &[u8]) {
    let (Some(r), _) = read::<CompareRequest>(body) else {
        return;
    };
    match CompareSpec::try_from(r) {
        Ok(s) => {
            assert!((2..=MAX_RUNS).contains(&s.runs.len()));
            assert!(s.reference < s.runs.len());
            assert!((10..=MAX_COMPARE_POINTS).contains(&s.points));
            assert_ne!(s.channel, quartercar::model::channels::Channel::T);
        }
        Err(WireError::Parameter { parameter, detail }) => {
            assert!(COMPARE_FIELDS.contains(&parameter), "{parameter}: {detail}");
        }
        Err(e) => panic!("a compare request refused without a parameter: {e}"),
    }
}

/// An accepted metadata document gives parse options the parser takes.
pub fn check_metadata(m: ExperimentMetadata, doc: Option<&Value>) {
    let had_params = m.params.is_some();
    match m.validate("upload") {
        Ok(spec) => {
            check_meta(&spec.meta);
            assert!(spec.rpm.is_none_or(|r| r > 0.0 && r <= MAX_RPM));
            assert!((1..=MAX_LOBES).contains(&spec.lobes));
            assert!(spec.load_kg.is_none_or(|l| within(l, (0.0, MAX_LOAD_KG))));
            assert!(spec.fps.is_none_or(|f| f > 0.0 && f <= MAX_FPS));
            assert_eq!(spec.params.is_some(), had_params);
            if let Some(p) = &spec.params {
                check_params(p);
            }
            let opts = spec.parse_options(Limits::default());
            let fixture = include_bytes!("../../fixtures/tracker/sample_tracker_tab.txt");
            if let Err(e) = parse_tracker(fixture, &opts) {
                assert_ne!(
                    e.code(),
                    "invalid_options",
                    "accepted metadata, refused options: {e}"
                );
            }
        }
        Err(e) => invalid(doc, &e),
    }
}

fn metadata_body(body: &[u8]) {
    if let (Some(m), doc) = read::<ExperimentMetadata>(body) {
        check_metadata(m, doc.as_ref());
    }
}

/// The small bodies of sessions, tokens and courses: read, and a token's scopes parsed.
fn small_bodies(body: &[u8]) {
    let _ = read::<LoginRequest>(body);
    let _ = read::<PasswordRequest>(body);
    let _ = read::<ReleaseRequest>(body);
    let _ = read::<BenchTokenRequest>(body);
    if let (Some(t), _) = read::<TokenRequest>(body)
        && let Some(text) = &t.scopes
    {
        match Scopes::parse(text) {
            Ok(set) => assert_eq!(Scopes::parse(&set.to_string()), Ok(set)),
            Err(name) => assert!(
                text.split([' ', ',']).any(|n| n == name),
                "{name:?} not in {text:?}"
            ),
        }
    }
}

// ---------------------------------------------------------------------------------------
// The targets.

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn simulation_bodies(b in body(simulations()), small in any::<bool>()) {
        simulation(&b, small);
    }

    #[test]
    fn excitation_profiles(
        t in prop::collection::vec(prop_oneof![
            4 => (0u32..5000).prop_map(|k| json!(f64::from(k) / 100.0)),
            1 => super::support::number(),
            1 => Just(json!("1")),
        ], 0..400),
        z in prop::collection::vec(prop_oneof![
            8 => (-100i32..100).prop_map(|k| json!(f64::from(k) / 1000.0)),
            1 => super::support::number(),
        ], 0..400),
        sorted in any::<bool>(),
    ) {
        let mut t = t;
        if sorted {
            t.sort_by(|a, b| a.as_f64().partial_cmp(&b.as_f64()).unwrap_or(std::cmp::Ordering::Equal));
        }
        let body = json!({"params": table1(), "excitation": {"kind": "profile", "t_s": t, "z_r_m": z},
            "duration_s": 1, "sample_rate_hz": 100});
        simulation(&serde_json::to_vec(&body).unwrap(), false);
    }

    #[test]
    fn sweep_bodies(b in body(sweeps())) {
        sweep(&b);
    }

    #[test]
    fn fit_bodies(b in body(fits()), two in any::<bool>()) {
        fit(&b, two);
    }

    #[test]
    fn modal_design_and_scale_bodies(b in body([modals(), designs(), scales()].concat())) {
        modal(&b);
        design(&b);
        scale(&b);
    }

    #[test]
    fn compare_bodies(b in body(compares())) {
        compare(&b);
    }

    #[test]
    fn experiment_metadata_bodies(b in body(metadata())) {
        metadata_body(&b);
    }

    #[test]
    fn session_token_and_course_bodies(b in body(vec![
        json!({"username": "ana", "password": "x"}),
        json!({"link": "abc", "password": "x"}),
        json!({"name": "lab PC", "scopes": "runs:read runs:write", "expires_at": "2030-01-01T00:00:00Z"}),
        json!({"results_release_at": "2030-01-01T00:00:00Z", "show_team_names": true}),
        json!({"team": "A", "name": "bench PC 3"}),
    ])) {
        small_bodies(&b);
    }
}

/// A sweep axis: a list of values, or a range with any number of steps.
fn axis() -> impl Strategy<Value = Value> {
    let value = prop_oneof![
        4 => (1u32..2000).prop_map(|v| json!(f64::from(v) / 10.0)),
        1 => super::support::number(),
    ];
    prop_oneof![
        2 => prop::collection::vec(value.clone(), 0..40).prop_map(Value::Array),
        3 => (value.clone(), value, prop_oneof![
                1u64..50,
                Just(MAX_POINTS as u64),
                Just(MAX_POINTS as u64 + 1),
                300u64..100_000,
                Just(u64::MAX),
            ], prop::sample::select(vec!["linear", "log"]))
            .prop_map(|(from, to, steps, scale)| json!({"from": from, "to": to, "steps": steps, "scale": scale})),
    ]
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn sweep_grids_above_the_cap_are_refused_before_they_are_made(
        axes in prop::collection::vec((prop::sample::select(VARIABLE.to_vec()), axis()), 1..9),
    ) {
        let vary: serde_json::Map<String, Value> =
            axes.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        let body = json!({"base": {"params": table1(), "excitation": {"kind": "step",
            "amplitude_m": 0.01}, "duration_s": 0.1, "sample_rate_hz": 100}, "vary": vary});
        sweep(&serde_json::to_vec(&body).unwrap());
    }

    #[test]
    fn documents_nested_past_the_depth_limit_are_refused_without_overflow(
        depth in 0usize..400,
        objects in any::<bool>(),
        at in prop::sample::select(vec!["excitation", "tags", "vary", "params", "metadata"]),
    ) {
        let inner = nested(depth, objects, json!(1));
        let mut doc = simulations()[3].clone();
        doc[at] = inner;
        // serde_json writes any depth; only its reader stops at 128.
        let text = serde_json::to_vec(&doc).unwrap();
        simulation(&text, false);
        let sweep_doc = json!({"base": doc, "vary": {"k_s": [1]}});
        sweep(&serde_json::to_vec(&sweep_doc).unwrap());
        metadata_body(&text);
        // Only a field that keeps any JSON (the excitation) reads that deep; any other
        // field refuses the first level of the wrong type.
        if depth > 130 && at == "excitation" {
            let syntax = matches!(parse_json::<SimulationRequest>(&text), Err(JsonError::Syntax { .. }));
            prop_assert!(syntax, "a document {} deep read as a simulation", depth);
        }
    }
}

#[test]
fn every_example_is_accepted() {
    // The seeds of the mutations are valid, so the mutations are near-valid.
    for b in simulations() {
        let r: SimulationRequest = parse_json(&serde_json::to_vec(&b).unwrap()).unwrap();
        check_simulation(
            &r.validate(DEFAULT_MAX_SAMPLES)
                .unwrap_or_else(|e| panic!("{b}: {e}")),
            DEFAULT_MAX_SAMPLES,
        );
    }
    for b in sweeps() {
        let r: SweepRequest = parse_json(&serde_json::to_vec(&b).unwrap()).unwrap();
        r.validate(DEFAULT_MAX_SAMPLES)
            .unwrap_or_else(|e| panic!("{b}: {e}"));
    }
    let (t, z_s, z_u) = track(true);
    for b in fits() {
        let r: FitRequest = parse_json(&serde_json::to_vec(&b).unwrap()).unwrap();
        r.validate(&Track {
            t: &t,
            z_s: &z_s,
            z_u: z_u.as_deref(),
        })
        .unwrap_or_else(|e| panic!("{b}: {e}"));
    }
    for b in metadata() {
        let r: ExperimentMetadata = parse_json(&serde_json::to_vec(&b).unwrap()).unwrap();
        r.validate("upload").unwrap_or_else(|e| panic!("{b}: {e}"));
    }
    for b in compares() {
        let r: CompareRequest = parse_json(&serde_json::to_vec(&b).unwrap()).unwrap();
        CompareSpec::try_from(r).unwrap_or_else(|e| panic!("{b}: {e}"));
    }
    assert!(points_into(&json!({"a": {"b": 1}}), "/a/c"));
    assert!(!points_into(&json!({"a": {"b": 1}}), "/x/c"));
}

#[test]
fn a_sweep_grid_above_the_cap_is_refused_without_making_its_values() {
    // The case the sweep-grid target shrank to: 200 000 points from two axes, refused at
    // /vary only after the 100 000 values of the range were made and checked (7.2 MB).
    let body = json!({"base": {"params": table1(), "excitation": {"kind": "step",
        "amplitude_m": 0.01}, "duration_s": 0.1, "sample_rate_hz": 100},
        "vary": {"m_s": [0.1, 0.1], "m_u": {"from": 0.1, "to": 0.1, "steps": 100_000, "scale": "linear"}}});
    // `sweep` asserts the refusal at /vary and the allocation bound.
    sweep(&serde_json::to_vec(&body).unwrap());
    let r: SweepRequest = parse_json(&serde_json::to_vec(&body).unwrap()).unwrap();
    let (result, allocated) = allocated_by(|| r.validate(DEFAULT_MAX_SAMPLES));
    assert_eq!(result.unwrap_err().pointer(), "/vary");
    assert!(allocated < 64 << 10, "{allocated} bytes");
}
