//! ISO 8608 random road profiles as a sum of sinusoids with seeded random phases.
//!
//! The displacement PSD of a full-size road is `G_d(n) = G_d(n0)·(n/n0)^(−w)` with
//! `n0 = 0.1 cycles/m`, waviness `w = 2`, and `G_d(n0)` the geometric mean of the class
//! (A: 16e-6 m³, each later class four times the one before, H: 262 144e-6 m³). The band
//! 0.011–2.83 cycles/m is split into [`BANDS`] logarithmic bands; band i contributes
//! `sqrt(2·G_d(n_i)·Δn_i)·cos(2π·n_i·x + φ_i)`, so the profile's variance equals the
//! integral of the PSD over the band. A `length_scale` s maps the full-size road onto a
//! model: the model road at distance x has height `s·z_full(x/s)`. Components above 45 % of
//! the sample rate (after the speed maps distance to time) are dropped to avoid aliasing.
//!
//! Phases come from `ChaCha8Rng::seed_from_u64(seed)` through this module's own arithmetic,
//! so a seed gives the same road on every platform and crate version.

use super::grid::Grid;
use super::oscillator::add_sine;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::ops::Range;

/// Number of logarithmic frequency bands in a generated road.
pub const BANDS: usize = 256;
/// Lowest spatial frequency of the generated band [cycles/m] (full scale).
pub const N_MIN: f64 = 0.011;
/// Highest spatial frequency of the generated band [cycles/m] (full scale).
pub const N_MAX: f64 = 2.83;
/// Reference spatial frequency n0 [cycles/m].
pub const N0: f64 = 0.1;

/// ISO 8608 road class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
pub enum RoadClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl RoadClass {
    /// Geometric-mean displacement PSD at n0 = 0.1 cycles/m, G_d(n0) [m³].
    #[must_use]
    pub fn g_d_n0(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Road {
    /// ISO 8608 class, `A` (very good) to `H` (very poor).
    pub class: RoadClass,
    /// Travel speed over the (scaled) road [m/s].
    pub speed_m_s: f64,
    /// Seed of the random phases; the same seed gives the same road.
    pub seed: u64,
    /// Geometric scale of the road: 1 for a full-size road, 0.1 for the 1:10 bench
    /// (lengths and heights scaled alike). Default 1.
    #[serde(default = "unit_scale")]
    pub length_scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

/// One sinusoidal component of a road, in spatial terms at full scale.
#[derive(Debug, Clone, Copy)]
struct Component {
    n_cycles_per_m: f64,
    amplitude_m: f64,
    phase_rad: f64,
}

fn components(class: RoadClass, seed: u64) -> Vec<Component> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let ratio = (N_MAX / N_MIN).powf(1.0 / BANDS as f64);
    (0..BANDS)
        .map(|i| {
            let lo = N_MIN * ratio.powi(i as i32);
            let hi = lo * ratio;
            let n = (lo * hi).sqrt();
            let psd = class.g_d_n0() * (n / N0).powi(-2);
            let unit = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
            Component {
                n_cycles_per_m: n,
                amplitude_m: (2.0 * psd * (hi - lo)).sqrt(),
                phase_rad: 2.0 * PI * unit,
            }
        })
        .collect()
}

/// Samples the road under the wheel on the samples `rows` of `grid` [m] (each sample the
/// same, bit for bit, whatever the rows).
#[must_use]
pub fn road_profile(road: &Road, grid: &Grid, rows: Range<usize>) -> Vec<f64> {
    let mut out = vec![0.0; rows.len()];
    let s = road.length_scale;
    for c in components(road.class, road.seed) {
        let f_hz = c.n_cycles_per_m * road.speed_m_s / s;
        if f_hz >= 0.45 * grid.sample_rate_hz {
            continue;
        }
        add_sine(
            &mut out,
            rows.start,
            s * c.amplitude_m,
            2.0 * PI * f_hz / grid.sample_rate_hz,
            c.phase_rad + PI / 2.0,
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn road(class: RoadClass, seed: u64) -> Road {
        Road {
            class,
            speed_m_s: 20.0,
            seed,
            length_scale: 1.0,
        }
    }

    #[test]
    fn variance_matches_the_integral_of_the_psd() {
        let grid = Grid {
            n_samples: 2_000_001,
            sample_rate_hz: 1000.0,
        };
        let z = road_profile(&road(RoadClass::C, 7), &grid, 0..grid.n_samples);
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / z.len() as f64;
        // ∫ G0·(n/n0)^-2 dn over [N_MIN, N_MAX] = G0·n0²·(1/N_MIN − 1/N_MAX).
        let expected = RoadClass::C.g_d_n0() * N0 * N0 * (1.0 / N_MIN - 1.0 / N_MAX);
        assert!((var / expected - 1.0).abs() < 0.05, "{var} vs {expected}");
    }

    #[test]
    fn same_seed_same_road_other_seed_other_road() {
        let grid = Grid {
            n_samples: 1000,
            sample_rate_hz: 100.0,
        };
        let a = road_profile(&road(RoadClass::B, 1), &grid, 0..grid.n_samples);
        assert_eq!(
            a,
            road_profile(&road(RoadClass::B, 1), &grid, 0..grid.n_samples)
        );
        assert_ne!(
            a,
            road_profile(&road(RoadClass::B, 2), &grid, 0..grid.n_samples)
        );
    }

    #[test]
    fn each_class_has_four_times_the_psd_of_the_one_before() {
        assert!((RoadClass::A.g_d_n0() - 16e-6).abs() < 1e-18);
        assert!((RoadClass::H.g_d_n0() - 262_144e-6).abs() < 1e-12);
    }

    #[test]
    fn a_scaled_road_is_the_full_road_shrunk_in_length_and_height() {
        let full_grid = Grid {
            n_samples: 500,
            sample_rate_hz: 200.0,
        };
        let full = road_profile(&road(RoadClass::D, 3), &full_grid, 0..full_grid.n_samples);
        let bench = Road {
            speed_m_s: 2.0,
            length_scale: 0.1,
            ..road(RoadClass::D, 3)
        };
        // Same time history scaled by 0.1: distance/scale over time is the same.
        let scaled = road_profile(&bench, &full_grid, 0..full_grid.n_samples);
        for (a, b) in full.iter().zip(&scaled) {
            assert!((a * 0.1 - b).abs() < 1e-12);
        }
    }
}
