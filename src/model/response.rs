//! Frequency response of the linear model to road input: z_s/z_r, z_u/z_r and travel/z_r.
//!
//! With `P(s) = det(s²·M + s·C + K)` the transfer functions are
//!
//! ```text
//! z_s/z_r    = (c_s·s + k_s)·(c_t·s + k_t) / P(s)
//! z_u/z_r    = (m_s·s² + c_s·s + k_s)·(c_t·s + k_t) / P(s)
//! travel/z_r = −m_s·s²·(c_t·s + k_t) / P(s)
//! ```
//!
//! Magnitudes are evaluated directly at `s = j·2π·f`. Phases [degrees] are the sums of the
//! arguments of the numerator and denominator factors, each continuous in frequency, so they
//! are unwrapped from 0 at f → 0 whatever the grid (negative is lag).

use super::modal::{characteristic_polynomial, eigenvalues, eval_polynomial};
use super::params::Params;
use super::validation::{Checker, ValidationError};
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Magnitude and phase of one transfer function on the frequency grid.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Transfer {
    /// |H| [-].
    pub mag: Vec<f64>,
    /// arg H [degrees], unwrapped from 0 at low frequency.
    pub phase_deg: Vec<f64>,
}

/// The maximum of |z_s/z_r|.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Peak {
    /// Frequency of the maximum [Hz].
    pub f_hz: f64,
    /// |z_s/z_r| there [-].
    pub mag: f64,
}

/// Frequency response on a grid.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct FrequencyResponse {
    /// Grid frequencies [Hz], log-spaced.
    pub f_hz: Vec<f64>,
    pub z_s: Transfer,
    pub z_u: Transfer,
    pub travel: Transfer,
    /// Peak of |z_s/z_r| between f_min and f_max, refined off the grid.
    pub z_s_peak: Peak,
}

/// A log-spaced frequency grid, as requested.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize, utoipa::ToSchema)]
pub struct FrequencyGrid {
    pub f_min_hz: f64,
    pub f_max_hz: f64,
    pub points: usize,
}

impl Default for FrequencyGrid {
    fn default() -> Self {
        Self {
            f_min_hz: 0.1,
            f_max_hz: 20.0,
            points: 200,
        }
    }
}

/// Most points a frequency grid may have.
pub const MAX_POINTS: usize = 10_000;

impl FrequencyGrid {
    /// Checks the grid, with pointers at the top level of the request.
    ///
    /// # Errors
    /// Non-positive or inverted bounds, or a point count outside 2..=10 000.
    pub fn validate(self) -> Result<Self, ValidationError> {
        let mut check = Checker::new();
        check.within("/f_min_hz", self.f_min_hz, 1e-6, 1e6);
        check.within("/f_max_hz", self.f_max_hz, 1e-6, 1e6);
        if check.is_clean() && self.f_min_hz >= self.f_max_hz {
            check.push("/f_max_hz", "must be greater than f_min_hz");
        }
        if !(2..=MAX_POINTS).contains(&self.points) {
            check.push("/points", format!("must be 2 to {MAX_POINTS}"));
        }
        check.finish(self)
    }

    /// The frequencies, `10^linspace(log10 f_min, log10 f_max, points)` like numpy's logspace.
    #[must_use]
    pub fn frequencies(&self) -> Vec<f64> {
        let (lo, hi) = (self.f_min_hz.log10(), self.f_max_hz.log10());
        let step = (hi - lo) / (self.points - 1) as f64;
        (0..self.points)
            .map(|i| {
                if i + 1 == self.points {
                    self.f_max_hz
                } else {
                    10f64.powf(lo + i as f64 * step)
                }
            })
            .collect()
    }
}

/// The three transfer functions at one frequency [Hz], as complex numbers.
#[derive(Debug, Clone, Copy)]
pub struct TransferAt {
    pub z_s: Complex<f64>,
    pub z_u: Complex<f64>,
    pub travel: Complex<f64>,
}

/// Precomputed factors of one parameter set's transfer functions.
pub struct Transfers {
    params: Params,
    poles: [Complex<f64>; 4],
    body_zeros: [Complex<f64>; 2],
    denominator: [f64; 5],
}

fn quadratic_roots(a: f64, b: f64, c: f64) -> [Complex<f64>; 2] {
    let disc = b * b - 4.0 * a * c;
    if disc >= 0.0 {
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let r1 = if q == 0.0 { 0.0 } else { q / a };
        let r2 = if q == 0.0 { 0.0 } else { c / q };
        [Complex::new(r1, 0.0), Complex::new(r2, 0.0)]
    } else {
        let re = -b / (2.0 * a);
        let im = (-disc).sqrt() / (2.0 * a);
        [Complex::new(re, -im), Complex::new(re, im)]
    }
}

/// arg(j·ω − root) [rad], continuous in ω for roots off the imaginary axis.
fn factor_phase(omega: f64, root: Complex<f64>) -> f64 {
    (omega - root.im).atan2(-root.re)
}

impl Transfers {
    #[must_use]
    pub fn new(p: &Params) -> Self {
        Self {
            params: *p,
            poles: eigenvalues(p),
            body_zeros: quadratic_roots(p.m_s, p.c_s, p.k_s),
            denominator: characteristic_polynomial(p),
        }
    }

    /// Complex values at `f_hz`.
    #[must_use]
    pub fn at(&self, f_hz: f64) -> TransferAt {
        let p = &self.params;
        let s = Complex::new(0.0, 2.0 * PI * f_hz);
        let den = eval_polynomial(&self.denominator, s);
        let tire = s * p.c_t + p.k_t;
        TransferAt {
            z_s: (s * p.c_s + p.k_s) * tire / den,
            z_u: (s * s * p.m_s + s * p.c_s + p.k_s) * tire / den,
            travel: -(s * s * p.m_s) * tire / den,
        }
    }

    /// |z_s/z_r| at `f_hz`.
    #[must_use]
    pub fn z_s_mag(&self, f_hz: f64) -> f64 {
        self.at(f_hz).z_s.norm()
    }

    /// Continuous phases [degrees] of z_s, z_u and travel over z_r at `f_hz`.
    #[must_use]
    pub fn phases_deg(&self, f_hz: f64) -> [f64; 3] {
        let p = &self.params;
        let w = 2.0 * PI * f_hz;
        let poles: f64 = self.poles.iter().map(|&l| factor_phase(w, l)).sum();
        let tire = (p.c_t * w).atan2(p.k_t);
        let z_s = (p.c_s * w).atan2(p.k_s) + tire - poles;
        let z_u = self
            .body_zeros
            .iter()
            .map(|&z| factor_phase(w, z))
            .sum::<f64>()
            + tire
            - poles;
        let travel = tire - poles;
        [z_s.to_degrees(), z_u.to_degrees(), travel.to_degrees()]
    }

    /// The maximum of |z_s/z_r| over `[f_min, f_max]`, refined by golden-section search.
    #[must_use]
    pub fn z_s_peak(&self, f_min: f64, f_max: f64) -> Peak {
        let scan = FrequencyGrid {
            f_min_hz: f_min,
            f_max_hz: f_max,
            points: 4000,
        }
        .frequencies();
        let best = (0..scan.len())
            .max_by(|&a, &b| self.z_s_mag(scan[a]).total_cmp(&self.z_s_mag(scan[b])))
            .unwrap_or(0);
        let mut lo = scan[best.saturating_sub(1)];
        let mut hi = scan[(best + 1).min(scan.len() - 1)];
        let ratio = (5f64.sqrt() - 1.0) / 2.0;
        while hi - lo > 1e-12 * hi {
            let a = hi - ratio * (hi - lo);
            let b = lo + ratio * (hi - lo);
            if self.z_s_mag(a) < self.z_s_mag(b) {
                lo = a;
            } else {
                hi = b;
            }
        }
        let f_hz = 0.5 * (lo + hi);
        Peak {
            f_hz,
            mag: self.z_s_mag(f_hz),
        }
    }
}

/// Frequency response of `p` on `grid`.
#[must_use]
pub fn frequency_response(p: &Params, grid: &FrequencyGrid) -> FrequencyResponse {
    let tf = Transfers::new(p);
    let f_hz = grid.frequencies();
    let mut out: [Transfer; 3] = std::array::from_fn(|_| Transfer {
        mag: Vec::with_capacity(f_hz.len()),
        phase_deg: Vec::with_capacity(f_hz.len()),
    });
    for &f in &f_hz {
        let h = tf.at(f);
        let phases = tf.phases_deg(f);
        for ((t, value), phase) in out.iter_mut().zip([h.z_s, h.z_u, h.travel]).zip(phases) {
            t.mag.push(value.norm());
            t.phase_deg.push(phase);
        }
    }
    let [z_s, z_u, travel] = out;
    FrequencyResponse {
        z_s_peak: tf.z_s_peak(grid.f_min_hz, grid.f_max_hz),
        f_hz,
        z_s,
        z_u,
        travel,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dc_gain_is_one_and_travel_vanishes() {
        let h = Transfers::new(&Params::TABLE1).at(1e-6);
        assert!((h.z_s.norm() - 1.0).abs() < 1e-9);
        assert!((h.z_u.norm() - 1.0).abs() < 1e-9);
        assert!(h.travel.norm() < 1e-9);
    }

    #[test]
    fn continuous_phase_agrees_with_the_complex_value() {
        let p = Params {
            c_t: 2.0,
            ..Params::TABLE1
        };
        let tf = Transfers::new(&p);
        for f in [0.3, 1.7, 5.0, 20.7, 80.0] {
            let h = tf.at(f);
            let phases = tf.phases_deg(f);
            for (value, phase) in [h.z_s, h.z_u, h.travel].into_iter().zip(phases) {
                let direct = value.arg();
                let d = (phase.to_radians() - direct).rem_euclid(2.0 * PI);
                assert!(
                    d.min(2.0 * PI - d) < 1e-9,
                    "f {f}: {phase} vs {}",
                    direct.to_degrees()
                );
            }
        }
    }

    #[test]
    fn rejects_an_inverted_grid() {
        let err = FrequencyGrid {
            f_min_hz: 10.0,
            f_max_hz: 1.0,
            points: 10,
        }
        .validate()
        .unwrap_err();
        assert_eq!(err.pointer(), "/f_max_hz");
    }
}
