//! Linear quarter-car parameters, SI units, validated on construction.

use super::limits::{MASS_RANGE_KG, MAX_DAMPING_N_S_M, STIFFNESS_RANGE_N_M};
use super::terms::{BumpStop, Terms};
use super::validation::{Checker, ValidationError};
use serde::{Deserialize, Serialize};

/// The six physical parameters of the linear 2-DOF model. Field names are the wire names.
///
/// Construct through [`Params::new`] (or [`ParamSet::validate`]) so that every value is
/// finite, masses and stiffnesses are positive and dampings are non-negative.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Params {
    /// Sprung mass m_s [kg].
    pub m_s: f64,
    /// Unsprung mass m_u [kg].
    pub m_u: f64,
    /// Suspension stiffness k_s [N/m].
    pub k_s: f64,
    /// Suspension damping c_s [N·s/m].
    pub c_s: f64,
    /// Tire stiffness k_t [N/m].
    pub k_t: f64,
    /// Tire damping c_t [N·s/m].
    pub c_t: f64,
}

/// Parameters as they arrive on the wire, before validation: the linear six and the
/// optional nonlinear terms of [`super::nonlinear`] (all off when absent, and then left out
/// when written back).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ParamSet {
    /// Sprung mass m_s [kg], > 0.
    pub m_s: f64,
    /// Unsprung mass m_u [kg], > 0.
    pub m_u: f64,
    /// Suspension stiffness k_s [N/m], > 0.
    pub k_s: f64,
    /// Suspension damping c_s [N·s/m], >= 0.
    pub c_s: f64,
    /// Tire stiffness k_t [N/m], > 0.
    pub k_t: f64,
    /// Tire damping c_t [N·s/m], >= 0; 0 when absent.
    #[serde(default)]
    pub c_t: f64,
    /// Coulomb friction on the sprung guide f_c_s [N], >= 0; 0 (off) when absent.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub f_c_s: f64,
    /// Coulomb friction on the unsprung guide f_c_u [N], >= 0; 0 (off) when absent.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub f_c_u: f64,
    /// Whether the tire may leave the road (contact force never negative); false when absent.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub lift_off: bool,
    /// Travel limits with a contact stiffness; none when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bump_stop: Option<BumpStop>,
}

#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl ParamSet {
    /// Checks every field, reporting pointers under `prefix` (e.g. `/params`).
    ///
    /// # Errors
    /// One [`super::validation::FieldError`] per invalid field.
    pub fn validate(&self, prefix: &str) -> Result<Params, ValidationError> {
        let mut check = Checker::new();
        self.check_into(prefix, &mut check);
        check.finish(self.to_params_unchecked())
    }

    /// Adds this input's field errors to an ongoing check.
    pub fn check_into(&self, prefix: &str, check: &mut Checker) {
        for (name, value, range) in [
            ("m_s", self.m_s, MASS_RANGE_KG),
            ("m_u", self.m_u, MASS_RANGE_KG),
            ("k_s", self.k_s, STIFFNESS_RANGE_N_M),
            ("k_t", self.k_t, STIFFNESS_RANGE_N_M),
        ] {
            let pointer = format!("{prefix}/{name}");
            if value.is_finite() && value > 0.0 {
                check.within(&pointer, value, range.0, range.1);
            } else {
                check.positive(&pointer, value);
            }
        }
        for (name, value) in [("c_s", self.c_s), ("c_t", self.c_t)] {
            let pointer = format!("{prefix}/{name}");
            check.non_negative(&pointer, value);
            if value.is_finite() && value > MAX_DAMPING_N_S_M {
                check.within(&pointer, value, 0.0, MAX_DAMPING_N_S_M);
            }
        }
        self.terms().check_into(prefix, check);
    }

    /// The nonlinear terms as given (checked by [`Self::check_into`]).
    #[must_use]
    pub fn terms(&self) -> Terms {
        Terms {
            f_c_s: self.f_c_s,
            f_c_u: self.f_c_u,
            lift_off: self.lift_off,
            bump_stop: self.bump_stop,
        }
    }

    /// The wire form of validated parameters and terms.
    #[must_use]
    pub fn from_parts(p: Params, terms: Terms) -> Self {
        Self {
            m_s: p.m_s,
            m_u: p.m_u,
            k_s: p.k_s,
            c_s: p.c_s,
            k_t: p.k_t,
            c_t: p.c_t,
            f_c_s: terms.f_c_s,
            f_c_u: terms.f_c_u,
            lift_off: terms.lift_off,
            bump_stop: terms.bump_stop,
        }
    }

    fn to_params_unchecked(self) -> Params {
        Params {
            m_s: self.m_s,
            m_u: self.m_u,
            k_s: self.k_s,
            c_s: self.c_s,
            k_t: self.k_t,
            c_t: self.c_t,
        }
    }
}

impl From<Params> for ParamSet {
    fn from(p: Params) -> Self {
        Self::from_parts(p, Terms::NONE)
    }
}

impl Params {
    /// The paper's Table 1 bench: m_s 1.6 kg, m_u 0.6 kg, k_s 200 N/m, c_s 8 N·s/m,
    /// k_t 10 000 N/m, no tire damping.
    pub const TABLE1: Self = Self {
        m_s: 1.6,
        m_u: 0.6,
        k_s: 200.0,
        c_s: 8.0,
        k_t: 10_000.0,
        c_t: 0.0,
    };

    /// Validated constructor.
    ///
    /// # Errors
    /// When a mass or stiffness is not finite and positive, or a damping is negative.
    pub fn new(
        m_s: f64,
        m_u: f64,
        k_s: f64,
        c_s: f64,
        k_t: f64,
        c_t: f64,
    ) -> Result<Self, ValidationError> {
        ParamSet::from(Params {
            m_s,
            m_u,
            k_s,
            c_s,
            k_t,
            c_t,
        })
        .validate("")
    }

    /// The same parameters with both dampings set to zero.
    #[must_use]
    pub fn undamped(self) -> Self {
        Self {
            c_s: 0.0,
            c_t: 0.0,
            ..self
        }
    }

    /// Static deflection of the tire under the total weight, (m_s + m_u)·g / k_t [m].
    #[must_use]
    pub fn tire_static_deflection_m(&self) -> f64 {
        (self.m_s + self.m_u) * STANDARD_GRAVITY / self.k_t
    }

    /// Static load on the tire, (m_s + m_u)·g [N].
    #[must_use]
    pub fn static_tire_load_n(&self) -> f64 {
        (self.m_s + self.m_u) * STANDARD_GRAVITY
    }
}

/// Standard gravity g [m/s²].
pub const STANDARD_GRAVITY: f64 = 9.80665;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_negative_stiffness_with_its_pointer() {
        let err = Params::new(1.6, 0.6, -5.0, 8.0, 1e4, 0.0).unwrap_err();
        assert_eq!(err.errors.len(), 1);
        assert_eq!(err.pointer(), "/k_s");
    }

    #[test]
    fn reports_every_bad_field() {
        let input = ParamSet {
            m_s: 0.0,
            m_u: f64::NAN,
            k_s: 1.0,
            c_s: -1.0,
            k_t: f64::INFINITY,
            ..ParamSet::from(Params::TABLE1)
        };
        let err = input.validate("/params").unwrap_err();
        let pointers: Vec<&str> = err.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert_eq!(
            pointers,
            ["/params/m_s", "/params/m_u", "/params/k_t", "/params/c_s"]
        );
    }

    #[test]
    fn rejects_absurd_magnitudes_that_would_overflow() {
        let err = Params::new(1e-300, 0.6, 1e300, 8.0, 1e4, 0.0).unwrap_err();
        let pointers: Vec<&str> = err.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert_eq!(pointers, ["/m_s", "/k_s"]);
    }

    #[test]
    fn accepts_zero_damping() {
        assert!(Params::new(1.0, 1.0, 1.0, 0.0, 1.0, 0.0).is_ok());
    }
}
