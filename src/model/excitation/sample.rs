//! Sampling the road input `z_r` [m] of an excitation on the run's grid
//! `t_k = k / sample_rate_hz` [s]; the engines hold the samples linearly in between.
//!
//! `none` and `release` have no road input (zeros). A cam starts at its lowest point, a
//! chirp sweeps over the whole run, a profile is interpolated linearly and held at its
//! ends. Phases of the chirp law are in radians, angular frequencies in rad/s.

use super::kinds::{Chirp, Excitation, Profile, Sweep};
use crate::model::grid::Grid;
use crate::model::oscillator::add_sine;
use crate::model::road::road_profile;
use std::f64::consts::PI;
use std::ops::Range;

impl Excitation {
    /// Samples z_r on `grid` [m].
    #[must_use]
    pub fn sample(&self, grid: &Grid) -> Vec<f64> {
        self.sample_rows(grid, 0..grid.n_samples)
    }

    /// Samples z_r on the samples `rows` of `grid` [m]: the same values, bit for bit, as
    /// those rows of [`Self::sample`] (a random road is still one draw over the run).
    #[must_use]
    pub fn sample_rows(&self, grid: &Grid, rows: Range<usize>) -> Vec<f64> {
        let fs = grid.sample_rate_hz;
        let time = |k: usize| k as f64 / fs;
        let (first, n) = (rows.start, rows.len());
        match self {
            Self::None | Self::Release(_) => vec![0.0; n],
            Self::Step(s) => rows
                .map(|k| {
                    if time(k) >= s.t0_s {
                        s.amplitude_m
                    } else {
                        0.0
                    }
                })
                .collect(),
            Self::Harmonic(h) => {
                let mut out = vec![0.0; n];
                add_sine(
                    &mut out,
                    first,
                    h.amplitude_m,
                    2.0 * PI * h.frequency_hz / fs,
                    h.phase_deg.to_radians(),
                );
                out
            }
            Self::Cam(c) => {
                let half = c.lift_m / 2.0;
                let mut out = vec![half; n];
                let omega = 2.0 * PI * c.rpm / 60.0 * f64::from(c.lobes);
                // −cos(x) = sin(x − π/2).
                add_sine(&mut out, first, half, omega / fs, -PI / 2.0);
                out
            }
            Self::Chirp(c) => {
                let span = grid.duration_s().max(f64::MIN_POSITIVE);
                rows.map(|k| c.amplitude_m * c.phase(time(k), span).0.sin())
                    .collect()
            }
            Self::Bump(b) => rows
                .map(|k| {
                    let x = (time(k) - b.t0_s) * b.speed_m_s;
                    if (0.0..=b.length_m).contains(&x) {
                        b.height_m / 2.0 * (1.0 - (2.0 * PI * x / b.length_m).cos())
                    } else {
                        0.0
                    }
                })
                .collect(),
            Self::Road(r) => road_profile(r, grid, rows),
            Self::Profile(p) => interpolate_profile(p, grid, rows),
        }
    }
}

impl Chirp {
    /// Phase [rad] and its rate, the angular frequency [rad/s], at `t` [s] of a sweep
    /// lasting `span` [s].
    #[must_use]
    pub fn phase(&self, t: f64, span: f64) -> (f64, f64) {
        let (f0, f1) = (self.f_start_hz, self.f_end_hz);
        match self.sweep {
            Sweep::Linear => {
                let rate = (f1 - f0) / span;
                (
                    2.0 * PI * t * (f0 + rate * t / 2.0),
                    2.0 * PI * (f0 + rate * t),
                )
            }
            Sweep::Log => {
                let ratio_ln = (f1 / f0).ln();
                if ratio_ln.abs() < 1e-12 {
                    (2.0 * PI * f0 * t, 2.0 * PI * f0)
                } else {
                    let growth = (t / span * ratio_ln).exp();
                    (
                        2.0 * PI * f0 * span / ratio_ln * (growth - 1.0),
                        2.0 * PI * f0 * growth,
                    )
                }
            }
        }
    }
}

fn interpolate_profile(p: &Profile, grid: &Grid, rows: Range<usize>) -> Vec<f64> {
    // The segment of the first sample's time, as a walk from the profile's start finds it.
    let t_first = rows.start as f64 / grid.sample_rate_hz;
    let mut seg = p
        .t_s
        .partition_point(|t| *t < t_first)
        .saturating_sub(1)
        .min(p.t_s.len().saturating_sub(2));
    rows.map(|k| {
        let t = k as f64 / grid.sample_rate_hz;
        let last = p.t_s.len() - 1;
        if t <= p.t_s[0] {
            return p.z_r_m[0];
        }
        if t >= p.t_s[last] {
            return p.z_r_m[last];
        }
        while p.t_s[seg + 1] < t {
            seg += 1;
        }
        let (t0, t1) = (p.t_s[seg], p.t_s[seg + 1]);
        let w = (t - t0) / (t1 - t0);
        p.z_r_m[seg] + w * (p.z_r_m[seg + 1] - p.z_r_m[seg])
    })
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::excitation::{Bump, Cam};

    fn grid() -> Grid {
        Grid {
            n_samples: 1001,
            sample_rate_hz: 100.0,
        }
    }

    #[test]
    fn cam_starts_at_rest_and_reaches_full_lift_half_a_cycle_later() {
        let e = Excitation::Cam(Cam {
            rpm: 60.0,
            lift_m: 0.02,
            lobes: 2,
        });
        let z = e.sample(&grid());
        assert!(z[0].abs() < 1e-15);
        // 2 Hz: half a cycle is 0.25 s = sample 25.
        assert!((z[25] - 0.02).abs() < 1e-15);
    }

    #[test]
    fn log_chirp_ends_at_its_end_frequency() {
        let c = Chirp {
            amplitude_m: 1.0,
            f_start_hz: 1.0,
            f_end_hz: 8.0,
            sweep: Sweep::Log,
        };
        let span = 10.0;
        let dt = 1e-6;
        let f_end = (c.phase(span, span).0 - c.phase(span - dt, span).0) / dt / 2.0 / PI;
        assert!((f_end - 8.0).abs() < 1e-3, "{f_end}");
    }

    #[test]
    fn profile_interpolates_and_holds_its_ends() {
        let e = Excitation::Profile(Profile {
            t_s: vec![1.0, 2.0],
            z_r_m: vec![0.0, 0.1],
        });
        let z = e.sample(&grid());
        assert_eq!(z[0], 0.0);
        assert!((z[150] - 0.05).abs() < 1e-15);
        assert_eq!(z[1000], 0.1);
    }

    #[test]
    fn bump_is_zero_outside_and_peaks_at_its_middle() {
        let e = Excitation::Bump(Bump {
            height_m: 0.05,
            length_m: 1.0,
            speed_m_s: 2.0,
            t0_s: 1.0,
        });
        let z = e.sample(&grid());
        assert_eq!(z[99], 0.0);
        assert!((z[125] - 0.05).abs() < 1e-15);
        assert_eq!(z[151], 0.0);
    }
}
