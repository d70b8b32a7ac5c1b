//! Road inputs that are smooth functions of time, evaluated between samples.
//!
//! The exact linear engine sees the road as the first-order hold of its samples (straight
//! lines between them, as `lsim` does), and so does the adaptive integrator for most
//! excitations: it lands on every sample where the held slope changes. The harmonic, cam
//! and chirp drives are analytic and infinitely smooth, so for them the integrator reads
//! `z_r(t)` and `ż_r(t)` from the formula at every stage instead, and its steps can span
//! many samples. On the sample grid the values are those of [`Excitation::sample`].
//!
//! Units: metres, seconds, radians.

use super::excitation::{Chirp, Excitation};
use super::grid::Grid;
use super::oscillator::add_sine;
use super::trig::sin_cos;
use std::f64::consts::PI;
use std::ops::Range;

/// A road `z_r(t)` [m] known in closed form, with its velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SmoothRoad {
    /// `offset + amplitude·sin(omega·t + phase)`.
    Sine {
        offset_m: f64,
        amplitude_m: f64,
        omega_rad_s: f64,
        phase_rad: f64,
    },
    /// `amplitude·sin(φ(t))` with the chirp's phase law over `span_s`.
    Chirp { chirp: Chirp, span_s: f64 },
}

impl SmoothRoad {
    /// The closed form of `excitation` over `grid`, for the kinds that have a smooth one.
    #[must_use]
    pub fn of(excitation: &Excitation, grid: &Grid) -> Option<Self> {
        match excitation {
            Excitation::Harmonic(h) => Some(Self::Sine {
                offset_m: 0.0,
                amplitude_m: h.amplitude_m,
                omega_rad_s: 2.0 * PI * h.frequency_hz,
                phase_rad: h.phase_deg.to_radians(),
            }),
            // lift/2·(1 − cos ωt) = lift/2 + lift/2·sin(ωt − π/2).
            Excitation::Cam(c) => Some(Self::Sine {
                offset_m: c.lift_m / 2.0,
                amplitude_m: c.lift_m / 2.0,
                omega_rad_s: 2.0 * PI * c.rpm / 60.0 * f64::from(c.lobes),
                phase_rad: -PI / 2.0,
            }),
            Excitation::Chirp(c) => Some(Self::Chirp {
                chirp: *c,
                span_s: grid.duration_s().max(f64::MIN_POSITIVE),
            }),
            Excitation::None
            | Excitation::Release(_)
            | Excitation::Step(_)
            | Excitation::Bump(_)
            | Excitation::Road(_)
            | Excitation::Profile(_) => None,
        }
    }

    /// `(z_r, ż_r)` at `t` [m, m/s].
    #[inline(always)]
    #[must_use]
    pub fn at(&self, t: f64) -> (f64, f64) {
        match self {
            Self::Sine {
                offset_m,
                amplitude_m,
                omega_rad_s,
                phase_rad,
            } => {
                let (sin, cos) = sin_cos(omega_rad_s * t + phase_rad);
                (
                    offset_m + amplitude_m * sin,
                    amplitude_m * omega_rad_s * cos,
                )
            }
            Self::Chirp { chirp, span_s } => {
                let (phase, rate) = chirp.phase(t, *span_s);
                let (sin, cos) = sin_cos(phase);
                (chirp.amplitude_m * sin, chirp.amplitude_m * rate * cos)
            }
        }
    }

    /// `ż_r` on the samples `rows` of `grid` [m/s] (each sample the same, bit for bit,
    /// whatever the rows).
    #[must_use]
    pub fn velocity_samples(&self, grid: &Grid, rows: Range<usize>) -> Vec<f64> {
        match self {
            // A·ω·cos θ = A·ω·sin(θ + π/2), by the sampled-sinusoid recurrence.
            Self::Sine {
                amplitude_m,
                omega_rad_s,
                phase_rad,
                ..
            } => {
                let mut out = vec![0.0; rows.len()];
                add_sine(
                    &mut out,
                    rows.start,
                    amplitude_m * omega_rad_s,
                    omega_rad_s / grid.sample_rate_hz,
                    phase_rad + PI / 2.0,
                );
                out
            }
            Self::Chirp { .. } => rows
                .map(|k| self.at(k as f64 / grid.sample_rate_hz).1)
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::excitation::{Cam, Harmonic, Sweep};

    fn grid() -> Grid {
        Grid {
            n_samples: 2001,
            sample_rate_hz: 200.0,
        }
    }

    fn smooth_kinds() -> Vec<Excitation> {
        let chirp = |sweep| Chirp {
            amplitude_m: 0.004,
            f_start_hz: 0.5,
            f_end_hz: 12.0,
            sweep,
        };
        vec![
            Excitation::Harmonic(Harmonic {
                amplitude_m: 0.01,
                frequency_hz: 2.9,
                phase_deg: 30.0,
            }),
            Excitation::Cam(Cam {
                rpm: 150.0,
                lift_m: 0.02,
                lobes: 2,
            }),
            Excitation::Chirp(chirp(Sweep::Linear)),
            Excitation::Chirp(chirp(Sweep::Log)),
        ]
    }

    #[test]
    fn values_on_the_grid_are_the_sampled_excitation() {
        let grid = grid();
        for e in smooth_kinds() {
            let road = SmoothRoad::of(&e, &grid).unwrap();
            let sampled = e.sample(&grid);
            for (k, z) in sampled.iter().enumerate() {
                let (value, _) = road.at(k as f64 / grid.sample_rate_hz);
                assert!((value - z).abs() < 1e-14, "{e:?} at {k}: {value} vs {z}");
            }
        }
    }

    #[test]
    fn velocity_is_the_derivative_of_the_value() {
        // Central differences with h = 1e-6 s are accurate to ~1e-9 m/s here.
        let h = 1e-6;
        for e in smooth_kinds() {
            let road = SmoothRoad::of(&e, &grid()).unwrap();
            for k in 1..200 {
                let t = f64::from(k) * 0.049;
                let numeric = (road.at(t + h).0 - road.at(t - h).0) / (2.0 * h);
                let (_, v) = road.at(t);
                assert!((v - numeric).abs() < 1e-7, "{e:?} at {t}: {v} vs {numeric}");
            }
        }
    }

    #[test]
    fn velocity_samples_are_the_velocity_on_the_grid() {
        let grid = grid();
        for e in smooth_kinds() {
            let road = SmoothRoad::of(&e, &grid).unwrap();
            for (k, v) in road
                .velocity_samples(&grid, 0..grid.n_samples)
                .iter()
                .enumerate()
            {
                let (_, exact) = road.at(k as f64 / grid.sample_rate_hz);
                assert!((v - exact).abs() < 1e-13, "{e:?} at {k}: {v} vs {exact}");
            }
        }
    }

    #[test]
    fn held_kinds_have_no_closed_form() {
        assert_eq!(SmoothRoad::of(&Excitation::None, &grid()), None);
    }
}
