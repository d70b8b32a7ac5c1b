//! Viscous or Coulomb decay, and the friction force of a dry-friction oscillator.

use std::f64::consts::PI;

use quartercar::analysis::friction::DecayModel;
use quartercar::analysis::{AnalysisContext, analyse_displacement};
use quartercar::model::params::Params;

use super::common::{damped_release, rel, tracker_track};

const K: f64 = 200.0;
const M: f64 = 1.6;
const F_C: f64 = 0.5;

/// 1-DOF oscillator m·ẍ + k·x = −F_c·sign(ẋ), released from rest at x0 at t = 0 (about
/// the spring's neutral position, 0). Piecewise analytic: each half cycle is a cosine of
/// ω = √(k/m) about +F_c/k (moving down) or −F_c/k (moving up); the motion sticks at the
/// first turning point within ±F_c/k.
fn coulomb_oscillator(x0: f64) -> impl Fn(f64) -> f64 {
    let omega = (K / M).sqrt();
    let d = F_C / K;
    let mut halves = Vec::new();
    let (mut start, mut x) = (0.0, x0);
    while x.abs() > d {
        let centre = d * x.signum();
        halves.push((start, x, Some(centre)));
        x = 2.0 * centre - x;
        start += PI / omega;
    }
    halves.push((start, x, None));
    move |t| {
        let &(t_s, x_s, centre) = halves.iter().rev().find(|h| h.0 <= t).unwrap_or(&halves[0]);
        centre.map_or(x_s, |c| c + (x_s - c) * (omega * (t - t_s)).cos())
    }
}

/// Series stiffness k_s·k_t/(k_s + k_t) = 200 N/m = K.
const PARAMS: Params = Params {
    m_s: M,
    m_u: 0.6,
    k_s: 400.0,
    c_s: 0.0,
    k_t: 400.0,
    c_t: 0.0,
};

#[test]
fn friction_force_of_a_noiseless_coulomb_oscillator_is_recovered_within_10_percent() {
    let x = coulomb_oscillator(0.051);
    let t: Vec<f64> = (0..601).map(|i| f64::from(i) / 60.0).collect();
    let z: Vec<f64> = t.iter().map(|&t| 0.37 + x(t)).collect();
    let ctx = AnalysisContext {
        params: Some(PARAMS),
        ..AnalysisContext::free()
    };
    let decay = analyse_displacement(&t, &z, &ctx)
        .unwrap()
        .free
        .unwrap()
        .decay
        .unwrap();
    assert_eq!(decay.better_fit, DecayModel::Coulomb, "{decay:?}");
    assert_eq!(decay.series_stiffness_n_per_m, Some(K));
    // 4·F_c/k = 10 mm per cycle.
    assert!(
        rel(decay.amplitude_drop_per_cycle_m, 0.010) < 0.02,
        "{decay:?}"
    );
    assert!(
        rel(decay.friction_force_n.unwrap(), F_C) < 0.10,
        "{decay:?}"
    );
}

#[test]
fn a_noisy_coulomb_track_is_classified_coulomb_and_a_viscous_one_viscous() {
    let x = coulomb_oscillator(0.081);
    for seed in 1..=3 {
        let (t, z) = tracker_track(8.0, seed, |t| 0.37 + x(t));
        let decay = analyse_displacement(&t, &z, &AnalysisContext::free())
            .unwrap()
            .free
            .unwrap()
            .decay
            .unwrap();
        assert_eq!(
            decay.better_fit,
            DecayModel::Coulomb,
            "seed {seed}: {decay:?}"
        );
        assert!(decay.friction_force_n.is_none(), "no params, no force");
        let (t, z) = tracker_track(8.0, seed, damped_release(1.70, 0.20, 0.37, 0.18, 0.35));
        let decay = analyse_displacement(&t, &z, &AnalysisContext::free())
            .unwrap()
            .free
            .unwrap()
            .decay
            .unwrap();
        assert_eq!(
            decay.better_fit,
            DecayModel::Viscous,
            "seed {seed}: {decay:?}"
        );
    }
}
