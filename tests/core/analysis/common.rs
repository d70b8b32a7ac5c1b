//! Synthetic tracks and fixtures shared by the tests.

use std::f64::consts::TAU;

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

use serde_json::Value;

/// Tracker's marking noise in the shared sample [m].
pub const MARKING_NOISE_M: f64 = 0.0007;

pub fn reference() -> Value {
    serde_json::from_str(include_str!("../../fixtures/reference.json")).expect("reference.json")
}

/// Numbers of `reference.json` at a path of object keys.
pub trait Reference {
    fn number(&self, path: &[&str]) -> f64;
    fn numbers(&self, path: &[&str]) -> Vec<f64>;
}

impl Reference for Value {
    fn number(&self, path: &[&str]) -> f64 {
        at(self, path)
            .as_f64()
            .unwrap_or_else(|| panic!("{path:?} is not a number"))
    }

    fn numbers(&self, path: &[&str]) -> Vec<f64> {
        at(self, path)
            .as_array()
            .unwrap_or_else(|| panic!("{path:?} is not an array"))
            .iter()
            .map(|v| v.as_f64().expect("a number"))
            .collect()
    }
}

fn at<'a>(value: &'a Value, path: &[&str]) -> &'a Value {
    path.iter().fold(value, |v, key| {
        v.get(key).unwrap_or_else(|| panic!("no key {key}"))
    })
}

/// Seeded standard normal deviates by Box–Muller.
pub struct Gaussian(ChaCha8Rng);

impl Gaussian {
    pub fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }

    fn uniform(&mut self) -> f64 {
        // 53 random bits, shifted off zero: (0, 1).
        ((self.0.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    pub fn sample(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    }
}

/// Rounds like Tracker's formatted export: t to 1 ms, z to four significant figures.
pub fn tracker_round(t: f64, z: f64) -> (f64, f64) {
    let t = (t * 1000.0).round() / 1000.0;
    let digits = 3 - z.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits);
    (t, (z * scale).round() / scale)
}

/// A 60 fps Tracker-like track of `height(t)`: Gaussian noise σ = 0.7 mm, Tracker rounding.
pub fn tracker_track(
    duration_s: f64,
    seed: u64,
    height: impl Fn(f64) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let mut noise = Gaussian::new(seed);
    let n = (duration_s * 60.0).round() as usize + 1;
    (0..n)
        .map(|i| {
            let t = i as f64 / 60.0;
            tracker_round(t, height(t) + MARKING_NOISE_M * noise.sample())
        })
        .unzip()
}

/// Free decay of a 1-DOF oscillator released from rest at `release_s`, displaced `d0`
/// above `rest`: rest + d0·e^{−στ}(cos ω_dτ + σ/ω_d·sin ω_dτ), held before the release.
pub fn damped_release(
    f_n: f64,
    zeta: f64,
    rest: f64,
    d0: f64,
    release_s: f64,
) -> impl Fn(f64) -> f64 {
    let omega = TAU * f_n;
    let sigma = zeta * omega;
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    move |t| {
        let tau = (t - release_s).max(0.0);
        rest + d0
            * (-sigma * tau).exp()
            * ((omega_d * tau).cos() + sigma / omega_d * (omega_d * tau).sin())
    }
}

/// Relative error.
pub fn rel(value: f64, truth: f64) -> f64 {
    (value / truth - 1.0).abs()
}
