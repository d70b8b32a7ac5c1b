//! Tracker-like free-decay tracks with known truth: 60 fps, σ = 0.7 mm marking noise,
//! Tracker's rounding (t to 1 ms, z to 4 significant figures), absolute heights (rest
//! 0.37 m, start 0.55 m), released after a short hold at a time between frames.

use quartercar::analysis::segment::SegmentBasis;
use quartercar::analysis::{AnalysisContext, DisplacementAnalysis, analyse_displacement};

use super::common::{Reference, damped_release, reference, rel, tracker_track};

const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

fn analyse(t: &[f64], z: &[f64]) -> DisplacementAnalysis {
    analyse_displacement(t, z, &AnalysisContext::free()).unwrap()
}

/// Worst relative errors of the fitted f_n and ζ over seeds and durations.
fn worst_fit_errors(f_n: f64, zeta: f64) -> (f64, f64) {
    let mut worst = (0.0f64, 0.0f64);
    for seed in SEEDS {
        for duration in [3.0, 5.0, 10.0] {
            let release = 0.3 + 0.0071 * seed as f64;
            let (t, z) = tracker_track(
                duration,
                seed,
                damped_release(f_n, zeta, 0.37, 0.18, release),
            );
            let a = analyse(&t, &z);
            assert_eq!(a.segment.basis, SegmentBasis::ReleaseAfterHold);
            assert!(
                (a.segment.start_s - release).abs() < 0.05,
                "{:?}",
                a.segment
            );
            let fit = a.free.as_ref().unwrap().damped_sine_fit.unwrap();
            assert!(fit.converged, "seed {seed}, {duration} s: {fit:?}");
            worst.0 = worst.0.max(rel(fit.natural_frequency_hz, f_n));
            worst.1 = worst.1.max(rel(fit.damping_ratio, zeta));
        }
    }
    worst
}

#[test]
fn fitted_frequency_and_damping_of_a_1_70_hz_zeta_0_20_track_are_within_0_5_and_5_percent() {
    let (f_err, zeta_err) = worst_fit_errors(1.70, 0.20);
    assert!(
        f_err < 0.005 && zeta_err < 0.05,
        "f_n {f_err:e}, ζ {zeta_err:e}"
    );
}

#[test]
fn fitted_frequency_and_damping_of_a_2_47_hz_zeta_0_15_track_are_within_0_5_and_5_percent() {
    let (f_err, zeta_err) = worst_fit_errors(2.47, 0.15);
    assert!(
        f_err < 0.005 && zeta_err < 0.05,
        "f_n {f_err:e}, ζ {zeta_err:e}"
    );
}

#[test]
fn fitted_body_mode_of_the_noisy_reference_2dof_track_is_within_0_5_and_5_percent() {
    let case = ["cases", "table1_k2_200"];
    let json = reference();
    let y = json.numbers(
        &[
            &case[..],
            &["free_vibration", "ground_step", "fs_60hz", "y_series"],
        ]
        .concat(),
    );
    let f_n = json.number(&[&case[..], &["modes", "sprung_body", "f_natural_hz"]].concat());
    let zeta = json.number(&[&case[..], &["modes", "sprung_body", "damping_ratio"]].concat());
    let hold_frames = 25;
    for seed in SEEDS {
        // The reference samples t = k/60 from the release; 25 held frames come first.
        let height = |t: f64| {
            let k = (t * 60.0).round() as usize;
            0.37 + y[k.saturating_sub(hold_frames).min(y.len() - 1)]
        };
        let (t, z) = tracker_track((y.len() + hold_frames - 1) as f64 / 60.0, seed, height);
        let free = analyse(&t, &z).free.unwrap();
        let fit = free.damped_sine_fit.unwrap();
        assert!(fit.converged);
        assert!(
            rel(fit.natural_frequency_hz, f_n) < 0.005,
            "seed {seed}: {fit:?}"
        );
        assert!(rel(fit.damping_ratio, zeta) < 0.05, "seed {seed}: {fit:?}");
    }
}

#[test]
fn rest_value_release_and_agreement_are_found_on_a_noisy_track() {
    let (t, z) = tracker_track(6.0, 7, damped_release(1.70, 0.20, 0.37, 0.18, 0.4123));
    let a = analyse(&t, &z);
    assert!((a.rest_value_m - 0.37).abs() < 0.001, "{}", a.rest_value_m);
    assert!(
        (a.noise_rms_m / 0.0007 - 1.0).abs() < 0.3,
        "{}",
        a.noise_rms_m
    );
    // The last held frame before 0.4123 s is 0.400 s; the first departure needs ~23 ms.
    assert!(
        (0.39..=0.45).contains(&a.segment.start_s),
        "{:?}",
        a.segment
    );
    assert!(a.warnings.iter().any(|w| w.code == "times_regularised"));
    let free = a.free.unwrap();
    assert!(
        free.agreement.as_ref().unwrap().agree,
        "{:?}",
        free.agreement
    );
    assert!(free.log_decrement.as_ref().unwrap().peaks_used >= 2);
    let fit = free.damped_sine_fit.unwrap();
    // The fit's standard errors are honest: the truth is within 4 of them.
    assert!((fit.natural_frequency_hz - 1.70).abs() < 4.0 * fit.natural_frequency_se_hz.unwrap());
    assert!((fit.damping_ratio - 0.20).abs() < 4.0 * fit.damping_ratio_se.unwrap());
    assert!(
        (fit.residual_rms_m / 0.00075 - 1.0).abs() < 0.2,
        "{}",
        fit.residual_rms_m
    );
    // Overshoot of an SDOF released from rest: e^{−ζπ/√(1−ζ²)} = 0.5266.
    let overshoot = a.summary.overshoot.unwrap();
    assert!((overshoot.fraction - 0.5266).abs() < 0.02, "{overshoot:?}");
}
