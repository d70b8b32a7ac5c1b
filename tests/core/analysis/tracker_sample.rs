//! The synthetic Tracker sample export (`tests/fixtures/tracker/sample_tracker_tab.txt`),
//! against the model it was generated with: f_n 1.6997 Hz, ζ 0.2008,
//! f_d 1.6651 Hz, δ 1.288, rest 0.370 m, first trough near 0.300 s.

use quartercar::analysis::segment::SegmentBasis;
use quartercar::analysis::{AnalysisContext, analyse_displacement};

use super::common::rel;

/// Columns t and y of the Tab/'.' export: two header rows, then `t\tx\ty`.
fn sample() -> (Vec<f64>, Vec<f64>) {
    include_str!("../../fixtures/tracker/sample_tracker_tab.txt")
        .lines()
        .skip(2)
        .map(|line| {
            let cells: Vec<f64> = line
                .trim_end()
                .split('\t')
                .map(|c| c.parse().unwrap())
                .collect();
            (cells[0], cells[2])
        })
        .unzip()
}

#[test]
fn tracker_sample_gives_its_ground_truth() {
    let (t, y) = sample();
    assert_eq!(t.len(), 181);
    let a = analyse_displacement(&t, &y, &AnalysisContext::free()).unwrap();
    assert!(
        (a.rest_value_m - 0.370).abs() < 0.002,
        "rest {}",
        a.rest_value_m
    );
    assert_eq!(a.segment.basis, SegmentBasis::ReleaseAtStart);
    assert_eq!(a.segment.start_index, 0);
    let free = a.free.as_ref().unwrap();
    let fit = free.damped_sine_fit.unwrap();
    assert!(fit.converged);
    assert!(rel(fit.natural_frequency_hz, 1.6997) < 0.005, "{fit:?}");
    assert!(rel(fit.damping_ratio, 0.2008) < 0.05, "{fit:?}");
    assert!(rel(fit.damped_frequency_hz, 1.6651) < 0.005, "{fit:?}");
    assert!((fit.residual_rms_m - 0.0007).abs() < 0.0002, "{fit:?}");
    let trough = a.summary.overshoot.unwrap();
    assert!((trough.time_s - 0.300).abs() < 0.017, "{trough:?}");
    assert!((0.370 - trough.value_m - 0.274).abs() < 0.002, "{trough:?}");
    let log = free.log_decrement.as_ref().unwrap();
    assert!(rel(log.logarithmic_decrement, 1.288) < 0.1, "{log:?}");
    assert!(
        free.agreement.as_ref().unwrap().agree,
        "{:?}",
        free.agreement
    );
}
