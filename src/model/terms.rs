//! The optional nonlinear terms of the bench model, all off by default: Coulomb friction
//! on the guide rods, tire lift-off, and bump stops limiting the suspension travel.
//!
//! Friction forces are in newtons, bump-stop clearances in metres from static
//! equilibrium (compression and extension, both positive), the stop stiffness in N/m.
//! With every term off ([`Terms::NONE`]) the model is the linear one and the exact linear
//! engine runs; how the terms act is [`super::force`].

use super::limits::STIFFNESS_RANGE_N_M;
use super::validation::Checker;
use serde::{Deserialize, Serialize};

/// Largest accepted friction force [N].
pub const MAX_FRICTION_N: f64 = 1e6;
/// Largest accepted bump-stop clearance [m].
pub const MAX_CLEARANCE_M: f64 = 1e3;

/// Travel limits with a contact stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BumpStop {
    /// Free travel in compression from static equilibrium, > 0 [m].
    pub compression_m: f64,
    /// Free travel in extension from static equilibrium, > 0 [m].
    pub extension_m: f64,
    /// Stiffness of the stop beyond either limit, > 0 [N/m].
    pub k_n_m: f64,
}

/// The optional nonlinear terms, all off by default.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, utoipa::ToSchema)]
pub struct Terms {
    /// Coulomb friction on the sprung guide f_c_s [N], >= 0.
    pub f_c_s: f64,
    /// Coulomb friction on the unsprung guide f_c_u [N], >= 0.
    pub f_c_u: f64,
    /// Whether the tire may leave the road.
    pub lift_off: bool,
    pub bump_stop: Option<BumpStop>,
}

impl Terms {
    /// Every term off: the linear model.
    pub const NONE: Self = Self {
        f_c_s: 0.0,
        f_c_u: 0.0,
        lift_off: false,
        bump_stop: None,
    };

    /// Whether every term is off, so the exact linear engine applies.
    #[must_use]
    pub fn is_linear(&self) -> bool {
        self.f_c_s == 0.0 && self.f_c_u == 0.0 && !self.lift_off && self.bump_stop.is_none()
    }

    /// Adds field errors under `prefix` (e.g. `/params`).
    pub fn check_into(&self, prefix: &str, check: &mut Checker) {
        for (name, value) in [("f_c_s", self.f_c_s), ("f_c_u", self.f_c_u)] {
            check.within(&format!("{prefix}/{name}"), value, 0.0, MAX_FRICTION_N);
        }
        if let Some(b) = &self.bump_stop {
            let at = |f: &str| format!("{prefix}/bump_stop/{f}");
            for (name, value) in [
                ("compression_m", b.compression_m),
                ("extension_m", b.extension_m),
            ] {
                if value.is_finite() && value > 0.0 {
                    check.within(&at(name), value, 0.0, MAX_CLEARANCE_M);
                } else {
                    check.positive(&at(name), value);
                }
            }
            check.within(
                &at("k_n_m"),
                b.k_n_m,
                STIFFNESS_RANGE_N_M.0,
                STIFFNESS_RANGE_N_M.1,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_points_at_each_bad_nonlinear_field() {
        let terms = Terms {
            f_c_s: -1.0,
            f_c_u: f64::NAN,
            lift_off: true,
            bump_stop: Some(BumpStop {
                compression_m: 0.0,
                extension_m: 0.1,
                k_n_m: -5.0,
            }),
        };
        let mut check = Checker::new();
        terms.check_into("/params", &mut check);
        let err = check.finish(()).unwrap_err();
        let pointers: Vec<_> = err.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert_eq!(
            pointers,
            [
                "/params/f_c_s",
                "/params/f_c_u",
                "/params/bump_stop/compression_m",
                "/params/bump_stop/k_n_m"
            ]
        );
    }
}
