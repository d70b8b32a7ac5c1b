//! Similitude between the 1:10 bench and a full car.
//!
//! Three base scales, each the ratio full car / bench: length `λ_L` (e.g. 10), mass `λ_M`
//! and time `λ_T`. Time is either **Froude** scaled, `λ_T = √λ_L`, which keeps gravity
//! (accelerations, static sag over travel, friction over weight) the same at both scales,
//! or **frequency** matched, `λ_T = 1`, which keeps every frequency. Mass defaults to
//! `λ_L³` (same density) unless given, e.g. from the two sprung masses. Every quantity
//! follows from its dimensions:
//!
//! | quantity | factor |
//! |---|---|
//! | mass m_s, m_u | λ_M |
//! | stiffness k_s, k_t | λ_M/λ_T² |
//! | damping c_s, c_t | λ_M/λ_T |
//! | force f_c_s, f_c_u, tire load | λ_M·λ_L/λ_T² |
//! | length (travel, displacement, clearance) | λ_L |
//! | frequency | 1/λ_T |
//! | acceleration | λ_L/λ_T² |
//! | time | λ_T |
//!
//! The dimensionless groups m_u/m_s, k_t/k_s, the damping ratios and the wheel-hop/body
//! frequency ratio are invariant under any such mapping, so a bench that matches a car's
//! groups behaves like it, scaled.

use super::modal::modal_table;
use super::params::Params;
use super::terms::{BumpStop, Terms};
use super::validation::Checker;
use serde::{Deserialize, Serialize};

/// How time scales between the bench and the car.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum TimeScaling {
    /// λ_T = √λ_L: the same gravity at both scales.
    #[default]
    Froude,
    /// λ_T = 1: the same frequencies at both scales.
    Frequency,
}

/// Which way to map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Bench values to full-car values.
    #[default]
    ToFull,
    /// Full-car values to bench values.
    ToModel,
}

/// A scale between the bench and a full car: length scale, time scaling and an optional
/// mass scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// λ_L = full-car length / bench length, e.g. 10 [-].
    pub length_scale: f64,
    pub time_scaling: TimeScaling,
    /// λ_M = full-car mass / bench mass [-]; λ_L³ when absent.
    pub mass_scale: Option<f64>,
}

/// The base and derived factors (full car / bench) of a scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Factors {
    pub length: f64,
    pub mass: f64,
    pub time: f64,
    pub stiffness: f64,
    pub damping: f64,
    pub force: f64,
    pub frequency: f64,
    pub acceleration: f64,
}

impl Scale {
    /// Checks the scale under `prefix`.
    pub fn check_into(&self, prefix: &str, check: &mut Checker) {
        check.within(
            &format!("{prefix}/length_scale"),
            self.length_scale,
            1e-3,
            1e3,
        );
        if let Some(m) = self.mass_scale {
            check.within(&format!("{prefix}/mass_scale"), m, 1e-9, 1e9);
        }
    }

    /// The factors of a checked scale.
    #[must_use]
    pub fn factors(&self) -> Factors {
        let l = self.length_scale;
        let m = self.mass_scale.unwrap_or(l * l * l);
        let t = match self.time_scaling {
            TimeScaling::Froude => l.sqrt(),
            TimeScaling::Frequency => 1.0,
        };
        Factors {
            length: l,
            mass: m,
            time: t,
            stiffness: m / (t * t),
            damping: m / t,
            force: m * l / (t * t),
            frequency: 1.0 / t,
            acceleration: l / (t * t),
        }
    }
}

impl Factors {
    /// The factors of the inverse mapping (car to bench).
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self {
            length: 1.0 / self.length,
            mass: 1.0 / self.mass,
            time: 1.0 / self.time,
            stiffness: 1.0 / self.stiffness,
            damping: 1.0 / self.damping,
            force: 1.0 / self.force,
            frequency: 1.0 / self.frequency,
            acceleration: 1.0 / self.acceleration,
        }
    }

    /// In `direction`: these factors or their inverse.
    #[must_use]
    pub fn toward(&self, direction: Direction) -> Self {
        match direction {
            Direction::ToFull => *self,
            Direction::ToModel => self.inverse(),
        }
    }

    /// Maps parameters and nonlinear terms.
    #[must_use]
    pub fn params(&self, p: &Params, terms: &Terms) -> (Params, Terms) {
        let params = Params {
            m_s: p.m_s * self.mass,
            m_u: p.m_u * self.mass,
            k_s: p.k_s * self.stiffness,
            c_s: p.c_s * self.damping,
            k_t: p.k_t * self.stiffness,
            c_t: p.c_t * self.damping,
        };
        let terms = Terms {
            f_c_s: terms.f_c_s * self.force,
            f_c_u: terms.f_c_u * self.force,
            lift_off: terms.lift_off,
            bump_stop: terms.bump_stop.map(|b| BumpStop {
                compression_m: b.compression_m * self.length,
                extension_m: b.extension_m * self.length,
                k_n_m: b.k_n_m * self.stiffness,
            }),
        };
        (params, terms)
    }

    /// The factor of a metric by its name's unit suffix (`_hz`, `_m`, `_m_s2`, `_s`,
    /// `_n`), 1 for dimensionless names (`zeta`, `ratio`, `fraction`); `None` when unknown.
    #[must_use]
    pub fn metric(&self, name: &str) -> Option<f64> {
        if name.ends_with("_hz") {
            Some(self.frequency)
        } else if name.ends_with("_m_s2") {
            Some(self.acceleration)
        } else if name.ends_with("_m") {
            Some(self.length)
        } else if name.ends_with("_s") {
            Some(self.time)
        } else if name.ends_with("_n") {
            Some(self.force)
        } else if name.ends_with("zeta") || name.ends_with("ratio") || name.ends_with("fraction") {
            Some(1.0)
        } else {
            None
        }
    }
}

/// The dimensionless groups of a parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Groups {
    /// m_u/m_s [-].
    pub mass_ratio: f64,
    /// k_t/k_s [-].
    pub stiffness_ratio: f64,
    /// Damping ratio of the body mode [-].
    pub body_zeta: f64,
    /// Damping ratio of the wheel-hop mode [-].
    pub wheel_hop_zeta: f64,
    /// Wheel-hop over body natural frequency [-].
    pub frequency_ratio: f64,
    /// f_c_s/(m_s·g) [-] (invariant under Froude scaling only).
    pub friction_ratio: f64,
}

/// The groups of `p` and `terms`.
#[must_use]
pub fn groups(p: &Params, terms: &Terms) -> Groups {
    let t = modal_table(p);
    Groups {
        mass_ratio: p.m_u / p.m_s,
        stiffness_ratio: p.k_t / p.k_s,
        body_zeta: t.body.damping_ratio,
        wheel_hop_zeta: t.wheel_hop.damping_ratio,
        frequency_ratio: t.wheel_hop.f_natural_hz / t.body.f_natural_hz,
        friction_ratio: terms.f_c_s / (p.m_s * super::params::STANDARD_GRAVITY),
    }
}

/// A parameter set and metrics to map between bench and full car.
#[derive(Debug, Clone, PartialEq)]
pub struct Scaling {
    pub params: Params,
    pub terms: super::terms::Terms,
    pub direction: Direction,
    /// The factors toward `direction`.
    pub factors: Factors,
    /// Metrics named by their unit suffix.
    pub metrics: std::collections::BTreeMap<String, f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn froude() -> Factors {
        Scale {
            length_scale: 10.0,
            time_scaling: TimeScaling::Froude,
            mass_scale: Some(250.0),
        }
        .factors()
    }

    #[test]
    fn froude_scaling_keeps_accelerations_and_divides_frequencies_by_root_ten() {
        let f = froude();
        assert!((f.acceleration - 1.0).abs() < 1e-12);
        assert!((f.frequency - 1.0 / 10f64.sqrt()).abs() < 1e-12);
        let (car, _) = f.params(&Params::TABLE1, &Terms::NONE);
        let ratio =
            modal_table(&car).body.f_natural_hz / modal_table(&Params::TABLE1).body.f_natural_hz;
        assert!((ratio - f.frequency).abs() < 1e-9, "{ratio}");
    }

    #[test]
    fn the_dimensionless_groups_survive_a_round_trip_and_the_values_come_back() {
        let terms = Terms {
            f_c_s: 0.4,
            ..Terms::NONE
        };
        for f in [
            froude(),
            Scale {
                length_scale: 10.0,
                time_scaling: TimeScaling::Frequency,
                mass_scale: None,
            }
            .factors(),
        ] {
            let (car, car_terms) = f.params(&Params::TABLE1, &terms);
            let (a, b) = (groups(&Params::TABLE1, &terms), groups(&car, &car_terms));
            for (x, y) in [
                (a.mass_ratio, b.mass_ratio),
                (a.stiffness_ratio, b.stiffness_ratio),
                (a.body_zeta, b.body_zeta),
                (a.wheel_hop_zeta, b.wheel_hop_zeta),
                (a.frequency_ratio, b.frequency_ratio),
            ] {
                assert!((x / y - 1.0).abs() < 1e-9, "{x} vs {y}");
            }
            let (back, back_terms) = f.inverse().params(&car, &car_terms);
            assert!((back.k_s / 200.0 - 1.0).abs() < 1e-12);
            assert!((back.c_s / 8.0 - 1.0).abs() < 1e-12);
            assert!((back_terms.f_c_s / 0.4 - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn metric_factors_follow_the_unit_suffix() {
        let f = froude();
        assert_eq!(f.metric("body_f_hz"), Some(f.frequency));
        assert_eq!(f.metric("travel_max_m"), Some(10.0));
        assert_eq!(f.metric("a_s_rms_m_s2"), Some(f.acceleration));
        assert_eq!(f.metric("body_zeta"), Some(1.0));
        assert_eq!(f.metric("banana"), None);
    }
}
