//! Properties that hold for every valid parameter set: finite output, energy that never
//! grows without input, linearity, and the static DC gain of one.

use proptest::prelude::*;
use quartercar::model::excitation::{Excitation, Harmonic, Step};
use quartercar::model::linear::simulate_all;
use quartercar::model::params::Params;
use quartercar::model::response::Transfers;
use quartercar::model::spec::{SimSpec, sample_count};

fn any_params() -> impl Strategy<Value = Params> {
    (
        0.05f64..500.0,
        0.01f64..100.0,
        1.0f64..1e6,
        0.0f64..1e4,
        1.0f64..1e7,
        0.0f64..1e3,
    )
        .prop_map(|(m_s, m_u, k_s, c_s, k_t, c_t)| {
            Params::new(m_s, m_u, k_s, c_s, k_t, c_t).unwrap()
        })
}

fn spec(
    params: Params,
    excitation: Excitation,
    initial: [f64; 4],
    rate: f64,
    duration: f64,
) -> SimSpec {
    SimSpec {
        params,
        excitation,
        initial,
        duration_s: duration,
        sample_rate_hz: rate,
        n_samples: sample_count(duration, rate).unwrap(),
    }
}

/// Mechanical energy of the free system [J]: kinetic + spring + tire.
fn energy(p: &Params, q: [f64; 4]) -> f64 {
    let [z_u, v_u, z_s, v_s] = q;
    0.5 * (p.m_u * v_u * v_u + p.m_s * v_s * v_s + p.k_s * (z_s - z_u).powi(2) + p.k_t * z_u * z_u)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn free_response_energy_never_grows(p in any_params(), z_s in -0.2f64..0.2, v_u in -1.0f64..1.0) {
        let run = simulate_all(&spec(p, Excitation::None, [0.0, v_u, z_s, 0.0], 2000.0, 1.0));
        let mut previous = f64::INFINITY;
        for k in 0..run.len() {
            let e = energy(&p, [run.z_u[k], run.v_u[k], run.z_s[k], run.v_s[k]]);
            prop_assert!(e.is_finite());
            prop_assert!(e <= previous * (1.0 + 1e-9) + 1e-300, "energy rose at {k}: {previous} -> {e}");
            previous = e;
        }
    }

    #[test]
    fn random_valid_parameters_give_finite_output(p in any_params(), f in 0.1f64..40.0) {
        let run = simulate_all(&spec(p, Excitation::Harmonic(Harmonic { amplitude_m: 0.01, frequency_hz: f, phase_deg: 0.0 }), [0.0; 4], 100.0, 5.0));
        for c in quartercar::model::channels::Channel::ALL {
            prop_assert!(run.channel(c).iter().all(|v| v.is_finite()), "{} not finite", c.name());
        }
    }

    #[test]
    fn response_is_linear_in_the_input(p in any_params(), a in 0.001f64..0.05) {
        let step = |amplitude_m| simulate_all(&spec(p, Excitation::Step(Step { amplitude_m, t0_s: 0.0 }), [0.0; 4], 500.0, 1.0));
        let one = step(a);
        let two = step(2.0 * a);
        for k in 0..one.len() {
            prop_assert!((two.z_s[k] - 2.0 * one.z_s[k]).abs() <= 1e-9 * a.max(one.z_s[k].abs()));
        }
    }

    #[test]
    fn static_gain_is_one(p in any_params()) {
        let h = Transfers::new(&p).at(1e-9);
        prop_assert!((h.z_s.norm() - 1.0).abs() < 1e-6);
        prop_assert!((h.z_u.norm() - 1.0).abs() < 1e-6);
    }
}

#[test]
fn a_step_settles_at_its_height_for_the_table1_bench() {
    let run = simulate_all(&spec(
        Params::TABLE1,
        Excitation::Step(Step {
            amplitude_m: 0.02,
            t0_s: 0.0,
        }),
        [0.0; 4],
        1000.0,
        20.0,
    ));
    let last = run.len() - 1;
    assert!((run.z_s[last] - 0.02).abs() < 1e-9);
    assert!((run.z_u[last] - 0.02).abs() < 1e-9);
}
