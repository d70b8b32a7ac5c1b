//! Eigenvalues, modes, time responses and transmissibility against scipy, with the
//! tolerances stated in `reference.json`.

use super::reference::{CASES, assert_abs, assert_rel, case, num, nums, params};
use quartercar::model::channels::SimulatedSeries;
use quartercar::model::excitation::{Excitation, Harmonic, Lift, Release};
use quartercar::model::linear::simulate_all;
use quartercar::model::modal::modal_table;
use quartercar::model::response::{FrequencyGrid, Transfers, frequency_response};
use quartercar::model::spec::{SimSpec, sample_count};

/// Tolerance for eigenvalues, modal frequencies and damping ratios (relative).
const MODAL_REL: f64 = 1e-9;
/// Tolerance for exactly discretised free-vibration samples [m].
const FREE_ABS_M: f64 = 1e-9;
/// Tolerance for forced responses with the same first-order hold [m].
const FORCED_ABS_M: f64 = 1e-10;

fn run(name: &str, excitation: Excitation, initial: [f64; 4], rate_hz: f64) -> SimulatedSeries {
    let spec = SimSpec {
        params: params(name),
        excitation,
        initial,
        duration_s: 10.0,
        sample_rate_hz: rate_hz,
        n_samples: sample_count(10.0, rate_hz).unwrap(),
    };
    simulate_all(&spec)
}

fn release(name: &str, lift: Lift, rate_hz: f64) -> SimulatedSeries {
    let excitation = Excitation::Release(Release {
        from_height_m: Some(0.55),
        rest_height_m: Some(0.37),
        displacement_m: None,
        lift,
    });
    let initial = excitation.initial_state(&params(name)).unwrap();
    run(name, excitation, initial, rate_hz)
}

#[test]
fn eigenvalues_match_scipy_to_1e_9() {
    for name in CASES {
        let table = modal_table(&params(name));
        let mut expected: Vec<[f64; 2]> = case(name)["eigenvalues"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| [num(&v[0]), num(&v[1])])
            .collect();
        expected.sort_by(|a, b| {
            (a[0].hypot(a[1]))
                .total_cmp(&b[0].hypot(b[1]))
                .then(a[1].total_cmp(&b[1]))
        });
        for (got, want) in table.eigenvalues.iter().zip(&expected) {
            let scale = want[0].hypot(want[1]);
            assert!(
                (got[0] - want[0]).hypot(got[1] - want[1]) <= MODAL_REL * scale,
                "{name}: {got:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn modal_tables_match_scipy_to_1e_9() {
    for name in CASES {
        let table = modal_table(&params(name));
        for (mode, key) in [
            (table.body, "sprung_body"),
            (table.wheel_hop, "unsprung_wheel_hop"),
        ] {
            let want = &case(name)["modes"][key];
            let what = |field: &str| format!("{name} {key} {field}");
            assert_rel(
                mode.f_undamped_hz,
                num(&want["f_undamped_b0_hz"]),
                MODAL_REL,
                &what("f_undamped_hz"),
            );
            assert_rel(
                mode.f_natural_hz,
                num(&want["f_natural_hz"]),
                MODAL_REL,
                &what("f_natural_hz"),
            );
            assert_rel(
                mode.f_damped_hz,
                num(&want["f_damped_hz"]),
                MODAL_REL,
                &what("f_damped_hz"),
            );
            assert_rel(
                mode.damping_ratio,
                num(&want["damping_ratio"]),
                MODAL_REL,
                &what("damping_ratio"),
            );
            assert_rel(
                mode.sigma_1_per_s,
                num(&want["sigma_1_per_s"]),
                MODAL_REL,
                &what("sigma"),
            );
            assert_rel(
                mode.zu_over_zs_undamped,
                num(&want["mode_shape_b0_x_over_y"]),
                MODAL_REL,
                &what("mode shape"),
            );
        }
    }
}

#[test]
fn bench_release_at_60_hz_matches_every_lsim_sample() {
    for name in CASES {
        let run = release(name, Lift::Bench, 60.0);
        let want = nums(&case(name)["free_vibration"]["ground_step"]["fs_60hz"]["y_series"]);
        assert_eq!(run.z_s.len(), want.len());
        for (k, (got, want)) in run.z_s.iter().zip(&want).enumerate() {
            assert_abs(*got, *want, FREE_ABS_M, &format!("{name} z_s[{k}]"));
        }
    }
}

#[test]
fn both_release_readings_match_checkpoints_and_first_samples() {
    for name in CASES {
        for (lift, key) in [
            (Lift::Bench, "ground_step"),
            (Lift::Body, "body_lift_release"),
        ] {
            for (rate, fs_key) in [(60.0, "fs_60hz"), (1000.0, "fs_1000hz")] {
                let run = release(name, lift, rate);
                let block = &case(name)["free_vibration"][key][fs_key];
                for (t, want) in block["y_checkpoints"].as_object().unwrap() {
                    let k = (t.parse::<f64>().unwrap() * rate).round() as usize;
                    assert_abs(
                        run.z_s[k],
                        num(want),
                        FREE_ABS_M,
                        &format!("{name} {key} {fs_key} z_s({t})"),
                    );
                }
                let trough = run.z_s.iter().copied().fold(f64::INFINITY, f64::min);
                assert_abs(trough, num(&block["y_first_trough"]), FREE_ABS_M, "trough");
                if let Some(first20) = block.get("y_first20") {
                    for (k, want) in nums(first20).iter().enumerate() {
                        let tol = (want.abs() * 1e-6).max(1e-15);
                        assert_abs(
                            run.z_s[k],
                            *want,
                            tol,
                            &format!("{name} {key} first20[{k}]"),
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn forced_harmonic_responses_match_lsim_foh() {
    for name in CASES {
        for f in [2.9, 3.9] {
            let block = &case(name)["forced_response_1khz"][format!("{f}hz")];
            let run = run(
                name,
                Excitation::Harmonic(Harmonic {
                    amplitude_m: 0.01,
                    frequency_hz: f,
                    phase_deg: 0.0,
                }),
                [0.0; 4],
                1000.0,
            );
            for (t, point) in block["checkpoints"].as_object().unwrap() {
                let k = (t.parse::<f64>().unwrap() * 1000.0).round() as usize;
                let what = format!("{name} {f} Hz at {t} s");
                assert_abs(run.z_s[k], num(&point["y"]), FORCED_ABS_M, &what);
                assert_abs(run.z_u[k], num(&point["x"]), FORCED_ABS_M, &what);
            }
            for (series, key) in [(&run.z_s, "y_first20"), (&run.z_u, "x_first20")] {
                for (k, want) in nums(&block[key]).iter().enumerate() {
                    let tol = (want.abs() * 1e-6).max(1e-15);
                    assert_abs(series[k], *want, tol, &format!("{name} {f} Hz {key}[{k}]"));
                }
            }
            let last2s = &run.z_s[8000..];
            let max = last2s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert_abs(
                max,
                num(&block["y_max_last2s"]),
                FORCED_ABS_M,
                "max of last 2 s",
            );
        }
    }
}

#[test]
fn transmissibility_matches_scipy_on_the_default_grid() {
    for name in CASES {
        let want = &case(name)["transmissibility_y_over_u"];
        let response = frequency_response(&params(name), &FrequencyGrid::default());
        let f_want = nums(&want["f_hz"]);
        let mag_want = nums(&want["mag"]);
        let phase_want = nums(&want["phase_deg"]);
        assert_eq!(response.f_hz.len(), f_want.len());
        for i in 0..f_want.len() {
            assert_rel(response.f_hz[i], f_want[i], 1e-11, "grid");
            assert_rel(
                response.z_s.mag[i],
                mag_want[i],
                1e-9,
                &format!("{name} mag[{i}]"),
            );
            assert_abs(
                response.z_s.phase_deg[i],
                phase_want[i],
                1e-6,
                &format!("{name} phase[{i}]"),
            );
        }
        let peak = &case(name)["transmissibility_peak"];
        assert_abs(response.z_s_peak.f_hz, num(&peak["f_hz"]), 1e-6, "peak f");
        assert_rel(response.z_s_peak.mag, num(&peak["mag"]), 1e-9, "peak mag");
    }
}

#[test]
fn steady_state_points_match_for_both_masses() {
    for name in CASES {
        let tf = Transfers::new(&params(name));
        for f in [2.9, 3.9] {
            let want = &case(name)["steady_state_points"][format!("{f}")];
            let h = tf.at(f);
            let [phase_s, phase_u, _] = tf.phases_deg(f);
            assert_rel(h.z_s.norm(), num(&want["y_over_u_mag"]), 1e-9, "z_s/z_r");
            assert_rel(h.z_u.norm(), num(&want["x_over_u_mag"]), 1e-9, "z_u/z_r");
            assert_abs(phase_s, num(&want["y_over_u_phase_deg"]), 1e-6, "z_s phase");
            assert_abs(phase_u, num(&want["x_over_u_phase_deg"]), 1e-6, "z_u phase");
        }
    }
}
