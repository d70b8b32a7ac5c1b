//! Against `reference.json`: the noiseless 2-DOF free response of the Table 1 bench and
//! its k_s = 400 N/m variant (60 Hz, 10 s, released from 0.18 m, `ground_step`).

use quartercar::analysis::{AnalysisContext, analyse_displacement, unpadded_fft_peak};

use super::common::{Reference, reference, rel};

const CASES: [&str; 2] = ["table1_k2_200", "variant_k2_400"];

fn free_response(case: &str) -> (Vec<f64>, Vec<f64>) {
    let y = reference().numbers(&[
        "cases",
        case,
        "free_vibration",
        "ground_step",
        "fs_60hz",
        "y_series",
    ]);
    let t = (0..y.len()).map(|k| k as f64 / 60.0).collect();
    (t, y)
}

fn body_mode(case: &str, key: &str) -> f64 {
    reference().number(&["cases", case, "modes", "sprung_body", key])
}

#[test]
fn fitted_damping_matches_table1_body_mode_to_0_1_percent() {
    for case in CASES {
        let (t, y) = free_response(case);
        let a = analyse_displacement(&t, &y, &AnalysisContext::free()).unwrap();
        let fit = a.free.unwrap().damped_sine_fit.unwrap();
        assert!(fit.converged, "{case}: {fit:?}");
        let f_err = rel(fit.natural_frequency_hz, body_mode(case, "f_natural_hz"));
        let zeta_err = rel(fit.damping_ratio, body_mode(case, "damping_ratio"));
        let fd_err = rel(fit.damped_frequency_hz, body_mode(case, "f_damped_hz"));
        assert!(
            f_err < 1e-3 && zeta_err < 1e-3 && fd_err < 1e-3,
            "{case}: f_n {f_err:e}, ζ {zeta_err:e}, f_d {fd_err:e}"
        );
    }
}

#[test]
fn all_three_estimates_agree_on_the_reference_free_response() {
    for case in CASES {
        let (t, y) = free_response(case);
        let free = analyse_displacement(&t, &y, &AnalysisContext::free())
            .unwrap()
            .free
            .unwrap();
        let agreement = free.agreement.as_ref().unwrap();
        assert_eq!(agreement.methods.len(), 3, "{case}: {agreement:?}");
        assert!(agreement.agree, "{case}: {agreement:?}");
        let log = free.log_decrement.as_ref().unwrap();
        let spectral = free.spectral.as_ref().unwrap();
        let f_d = body_mode(case, "f_damped_hz");
        let zeta = body_mode(case, "damping_ratio");
        // Stated accuracies of the two simpler estimators on noiseless data.
        assert!(
            rel(log.damped_frequency_hz.unwrap(), f_d) < 5e-3,
            "{case}: {log:?}"
        );
        assert!(rel(log.damping_ratio, zeta) < 0.02, "{case}: {log:?}");
        assert!(
            rel(spectral.damped_frequency_hz, f_d) < 5e-3,
            "{case}: {spectral:?}"
        );
        assert!(
            rel(spectral.damping_ratio.unwrap(), zeta) < 0.05,
            "{case}: {spectral:?}"
        );
    }
}

#[test]
fn unpadded_fft_peak_reproduces_the_reference_bins_18_and_25() {
    for (case, bin) in CASES.into_iter().zip([18, 25]) {
        let (_, y) = free_response(case);
        let peak = unpadded_fft_peak(&y, 60.0).unwrap();
        let path = [
            "cases",
            case,
            "free_vibration",
            "ground_step",
            "fs_60hz",
            "fft_peak",
        ];
        let expected_hz = reference().number(&[&path[..], &["f_peak_hz"]].concat());
        assert_eq!(peak.bin, bin);
        assert_eq!(
            peak.bin as f64,
            reference().number(&[&path[..], &["bin"]].concat())
        );
        assert!((peak.frequency_hz - expected_hz).abs() < 1e-9);
    }
}

#[test]
fn served_spectrum_of_the_reference_response_shows_the_plain_fft_peak_too() {
    let (t, y) = free_response("table1_k2_200");
    let s = analyse_displacement(&t, &y, &AnalysisContext::free())
        .unwrap()
        .spectrum;
    assert_eq!(s.n_fft, 8192);
    assert_eq!(s.unpadded_peak.unwrap().bin, 18);
    // The interpolated Hann peak of the decay sits at the damped frequency, not at the
    // 0.1 Hz bin the plain FFT gives.
    let peak = s.peak.unwrap().frequency_hz;
    assert!(
        (peak - body_mode("table1_k2_200", "f_damped_hz")).abs() < 0.005,
        "{peak}"
    );
}
