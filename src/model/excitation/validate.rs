//! Validation of an excitation against the run it drives: field ranges, the Nyquist limit
//! of the run's sample rate for periodic drives, and the shape of a tabulated profile.
//!
//! Errors name the JSON pointer of the field under the excitation's own pointer (e.g.
//! `/excitation/frequency_hz`). Displacements are limited to ±[`MAX_DISPLACEMENT_M`] m.

use super::kinds::{Excitation, Profile};
use crate::model::grid::Grid;
use crate::model::validation::Checker;

/// Largest displacement any excitation may ask for [m].
pub const MAX_DISPLACEMENT_M: f64 = 10.0;
/// Most points a tabulated `profile` may carry.
pub const MAX_PROFILE_POINTS: usize = 1_000_000;

impl Excitation {
    /// Adds this excitation's field errors for a run on `grid` to an ongoing check.
    pub fn check_into(&self, pointer: &str, grid: &Grid, check: &mut Checker) {
        let at = |field: &str| format!("{pointer}/{field}");
        let displacement = |check: &mut Checker, field: &str, v: f64| {
            check.within(&at(field), v, -MAX_DISPLACEMENT_M, MAX_DISPLACEMENT_M);
        };
        let below_nyquist = |check: &mut Checker, field: &str, f: f64| {
            if f.is_finite() && f > 0.0 && f >= grid.nyquist_hz() {
                check.push(
                    at(field),
                    format!(
                        "{f} Hz is at or above the Nyquist frequency {} Hz of the run: raise sample_rate_hz",
                        grid.nyquist_hz()
                    ),
                );
            } else {
                check.positive(&at(field), f);
            }
        };
        match self {
            Self::None => {}
            Self::Release(r) => match (r.from_height_m, r.rest_height_m, r.displacement_m) {
                (Some(from), Some(rest), None) => {
                    displacement(check, "from_height_m", from);
                    displacement(check, "rest_height_m", rest);
                }
                (None, None, Some(d)) => displacement(check, "displacement_m", d),
                (_, _, Some(_)) => check.push(
                    at("displacement_m"),
                    "give either displacement_m or both from_height_m and rest_height_m, not both",
                ),
                (Some(_), None, None) => {
                    check.push(at("rest_height_m"), "is required with from_height_m")
                }
                (None, Some(_), None) => {
                    check.push(at("from_height_m"), "is required with rest_height_m")
                }
                (None, None, None) => check.push(
                    at("from_height_m"),
                    "give from_height_m and rest_height_m (e.g. 0.55 and 0.37), or displacement_m",
                ),
            },
            Self::Step(s) => {
                displacement(check, "amplitude_m", s.amplitude_m);
                check.within(&at("t0_s"), s.t0_s, 0.0, f64::MAX);
            }
            Self::Harmonic(h) => {
                displacement(check, "amplitude_m", h.amplitude_m);
                below_nyquist(check, "frequency_hz", h.frequency_hz);
                check.finite(&at("phase_deg"), h.phase_deg);
            }
            Self::Cam(c) => {
                check.within(&at("rpm"), c.rpm, f64::MIN_POSITIVE, 1e5);
                displacement(check, "lift_m", c.lift_m);
                if !(1..=64).contains(&c.lobes) {
                    check.push(at("lobes"), format!("must be 1 to 64, got {}", c.lobes));
                } else if c.rpm.is_finite() {
                    below_nyquist(check, "rpm", c.rpm / 60.0 * f64::from(c.lobes));
                }
            }
            Self::Chirp(c) => {
                displacement(check, "amplitude_m", c.amplitude_m);
                below_nyquist(check, "f_start_hz", c.f_start_hz);
                below_nyquist(check, "f_end_hz", c.f_end_hz);
            }
            Self::Bump(b) => {
                displacement(check, "height_m", b.height_m);
                check.within(&at("length_m"), b.length_m, 1e-6, 1e6);
                check.within(&at("speed_m_s"), b.speed_m_s, 1e-6, 1e4);
                check.within(&at("t0_s"), b.t0_s, 0.0, f64::MAX);
            }
            Self::Road(r) => {
                check.within(&at("speed_m_s"), r.speed_m_s, 1e-3, 1e3);
                check.within(&at("length_scale"), r.length_scale, 1e-3, 1e3);
            }
            Self::Profile(p) => check_profile(p, pointer, check),
        }
    }
}

fn check_profile(p: &Profile, pointer: &str, check: &mut Checker) {
    if p.t_s.len() != p.z_r_m.len() {
        check.push(
            format!("{pointer}/z_r_m"),
            format!(
                "has {} values but t_s has {}: they must pair up",
                p.z_r_m.len(),
                p.t_s.len()
            ),
        );
        return;
    }
    if p.t_s.len() < 2 || p.t_s.len() > MAX_PROFILE_POINTS {
        check.push(
            format!("{pointer}/t_s"),
            format!(
                "must have 2 to {MAX_PROFILE_POINTS} points, got {}",
                p.t_s.len()
            ),
        );
        return;
    }
    for (i, (&t, &z)) in p.t_s.iter().zip(&p.z_r_m).enumerate() {
        if !t.is_finite() || (i > 0 && t <= p.t_s[i - 1]) {
            check.push(
                format!("{pointer}/t_s/{i}"),
                "times must be finite and strictly increasing",
            );
            return;
        }
        if !(z.is_finite() && z.abs() <= MAX_DISPLACEMENT_M) {
            check.push(
                format!("{pointer}/z_r_m/{i}"),
                format!("must be a finite height within ±{MAX_DISPLACEMENT_M} m, got {z}"),
            );
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::excitation::Harmonic;

    fn grid() -> Grid {
        Grid {
            n_samples: 1001,
            sample_rate_hz: 100.0,
        }
    }

    #[test]
    fn harmonic_at_nyquist_is_rejected() {
        let e = Excitation::Harmonic(Harmonic {
            amplitude_m: 0.01,
            frequency_hz: 50.0,
            phase_deg: 0.0,
        });
        let mut check = Checker::new();
        e.check_into("/excitation", &grid(), &mut check);
        let err = check.finish(()).unwrap_err();
        assert_eq!(err.pointer(), "/excitation/frequency_hz");
    }
}
