//! Synthetic tracks and start specs shared by the unit tests of the fit.
//!
//! Tracks are 5 s at 60 fps, released 0.2 s in with the marker at rest height 0.37 m,
//! with seeded Gaussian marking noise [m]; start specs are Table 1 with `k_s` = 150 N/m
//! and `c_s` = 5 N·s/m instead of 200 and 8.

use super::parameter::FitParam;
use super::residuals::{Model, simulation_rate_hz};
use super::spec::{FitSpec, Track};
use crate::model::budget::Meter;
use crate::model::excitation::Lift;
use crate::model::params::Params;
use crate::model::terms::Terms;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use std::collections::BTreeMap;
use std::ops::ControlFlow;

/// A synthetic track of the model `truth` at 60 fps for 5 s, with Gaussian noise of
/// `noise_m` (Box–Muller on a seeded ChaCha stream), offset 0.37 m, released at 0.2 s.
pub(super) fn synthetic(
    params: Params,
    terms: Terms,
    noise_m: f64,
    seed: u64,
) -> (Vec<f64>, Vec<f64>) {
    let spec = FitSpec {
        params,
        terms,
        excitation: None,
        lift: Lift::Bench,
        offset_m: 0.37,
        offset_u_m: 0.0,
        t0_s: 0.2,
        z0_m: 0.05,
        free: Vec::new(),
        bounds: BTreeMap::new(),
    };
    let t: Vec<f64> = (0..=300).map(|k| f64::from(k) / 60.0).collect();
    let m = Model {
        track: Track {
            t: &t,
            z_s: &vec![0.0; t.len()],
            z_u: None,
        },
        spec: &spec,
        transforms: Vec::new(),
        rate_hz: simulation_rate_hz(&t),
        meter: &Meter::unlimited(),
    };
    let clean = m.residuals(&m.apply(&[])).unwrap().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let z = clean
        .iter()
        .map(|c| {
            let (a, b) = (uniform().max(1e-300), uniform());
            c + noise_m * (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
        })
        .collect();
    (t, z)
}

pub(super) fn start(free: &[FitParam], terms: Terms) -> FitSpec {
    FitSpec {
        params: Params {
            k_s: 150.0,
            c_s: 5.0,
            ..Params::TABLE1
        },
        terms,
        excitation: None,
        lift: Lift::Bench,
        offset_m: 0.36,
        offset_u_m: 0.0,
        t0_s: 0.15,
        z0_m: 0.04,
        free: free.to_vec(),
        bounds: BTreeMap::new(),
    }
}

pub(super) fn go(_: usize) -> ControlFlow<()> {
    ControlFlow::Continue(())
}
