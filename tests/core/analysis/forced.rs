//! A cam-driven run: steady sine at 2.9 Hz plus the start-up transient of the body mode
//! (from rest), 60 fps, σ = 0.7 mm noise, Tracker rounding.

use std::f64::consts::TAU;

use quartercar::analysis::forced::FrequencySource;
use quartercar::analysis::segment::SegmentBasis;
use quartercar::analysis::{AnalysisContext, analyse_displacement};

use super::common::{rel, tracker_track};

const F: f64 = 2.9;
/// |z_s/z_r| and phase of the Table 1 bench at 2.9 Hz (reference.json).
const RATIO: f64 = 0.684_692_686_016_988_3;
const PHASE_DEG: f64 = -121.961_565_325_598_53;
const ROAD_M: f64 = 0.02;
const LEVEL_M: f64 = 0.40;

/// Steady response plus a body-mode transient that starts the motion from rest.
fn cam_run(t: f64) -> f64 {
    let (amplitude, phi) = (RATIO * ROAD_M, PHASE_DEG.to_radians());
    let omega = TAU * F;
    let (sigma, omega_d) = (2.411, 10.826);
    let b = -amplitude * phi.sin();
    let c = (sigma * b - amplitude * omega * phi.cos()) / omega_d;
    LEVEL_M
        + amplitude * (omega * t + phi).sin()
        + (-sigma * t).exp() * (b * (omega_d * t).cos() + c * (omega_d * t).sin())
}

#[test]
fn steady_amplitude_phase_and_frequency_of_a_2_9_hz_run_are_within_1_percent_2_degrees_and_0_5_percent()
 {
    assert!(cam_run(0.0) - LEVEL_M < 1e-12 && (cam_run(1e-6) - cam_run(0.0)).abs() < 1e-9);
    for seed in 1..=5 {
        let (t, z) = tracker_track(10.0, seed, cam_run);
        let ctx = AnalysisContext {
            road_amplitude_m: Some(ROAD_M),
            ..AnalysisContext::forced()
        };
        let a = analyse_displacement(&t, &z, &ctx).unwrap();
        assert_eq!(
            a.segment.basis,
            SegmentBasis::SteadyState,
            "{:?}",
            a.warnings
        );
        assert!(
            a.segment.dropped_s > 0.3 && a.segment.dropped_s < 4.0,
            "{:?}",
            a.segment
        );
        let r = a.forced.unwrap();
        assert_eq!(r.frequency_source, FrequencySource::SpectralPeak);
        assert!(rel(r.frequency_hz, F) < 0.005, "seed {seed}: {r:?}");
        assert!(
            rel(r.amplitude_m, RATIO * ROAD_M) < 0.01,
            "seed {seed}: {r:?}"
        );
        assert!((r.phase_deg - PHASE_DEG).abs() < 2.0, "seed {seed}: {r:?}");
        assert!(
            rel(r.amplitude_ratio.unwrap(), RATIO) < 0.01,
            "seed {seed}: {r:?}"
        );
        assert!((r.offset_m - LEVEL_M).abs() < 0.001);
        assert!((a.rest_value_m - LEVEL_M).abs() < 0.001);
    }
}

#[test]
fn a_given_excitation_frequency_is_used_and_checked_against_the_spectrum() {
    let (t, z) = tracker_track(10.0, 9, cam_run);
    let given = AnalysisContext {
        excitation_frequency_hz: Some(F),
        ..AnalysisContext::forced()
    };
    let r = analyse_displacement(&t, &z, &given)
        .unwrap()
        .forced
        .unwrap();
    assert_eq!(r.frequency_source, FrequencySource::Given);
    assert_eq!(r.frequency_hz, F);
    assert!((r.phase_deg - PHASE_DEG).abs() < 2.0);
    assert!(r.amplitude_ratio.is_none());
    // Two lobes at 90 rpm would be 3.0 Hz: 3 % off the data, which the analysis flags.
    let wrong = AnalysisContext {
        excitation_frequency_hz: Some(3.0),
        ..AnalysisContext::forced()
    };
    let a = analyse_displacement(&t, &z, &wrong).unwrap();
    assert!(
        a.warnings
            .iter()
            .any(|w| w.code == "excitation_frequency_mismatch")
    );
}
