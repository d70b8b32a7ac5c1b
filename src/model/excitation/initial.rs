//! Initial states: the `initial` of a request, and the state a `release` imposes from its
//! readings (held and rest heights, or a displacement).
//!
//! States are `[z_u, v_u, z_s, v_s]`, deviations from static equilibrium [m, m/s]. A
//! release of `d` above equilibrium starts at rest with `z_s = d` and `z_u = d` (`bench`
//! lift) or `z_u = k_s·d/(k_s + k_t)` (`body` lift, the wheel in balance).

use super::kinds::{Excitation, Lift};
use super::validate::MAX_DISPLACEMENT_M;
use crate::model::params::Params;
use crate::model::validation::Checker;
use crate::model::{STATES, V_S, V_U, Z_S, Z_U};
use serde::{Deserialize, Serialize};

/// Initial state of the model, deviations from equilibrium [m, m/s]. Absent fields are 0.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// Sprung displacement z_s [m].
    pub z_s: f64,
    /// Unsprung displacement z_u [m].
    pub z_u: f64,
    /// Sprung velocity v_s [m/s].
    pub v_s: f64,
    /// Unsprung velocity v_u [m/s].
    pub v_u: f64,
}

impl Initial {
    /// The state vector `[z_u, v_u, z_s, v_s]`.
    #[must_use]
    pub fn state(&self) -> [f64; STATES] {
        let mut q = [0.0; STATES];
        q[Z_U] = self.z_u;
        q[V_U] = self.v_u;
        q[Z_S] = self.z_s;
        q[V_S] = self.v_s;
        q
    }

    pub(crate) fn check_into(&self, prefix: &str, check: &mut Checker) {
        for (name, value) in [("z_s", self.z_s), ("z_u", self.z_u)] {
            check.within(
                &format!("{prefix}/{name}"),
                value,
                -MAX_DISPLACEMENT_M,
                MAX_DISPLACEMENT_M,
            );
        }
        for (name, value) in [("v_s", self.v_s), ("v_u", self.v_u)] {
            check.within(&format!("{prefix}/{name}"), value, -1e3, 1e3);
        }
    }
}

impl Excitation {
    /// Static rest height to add to displacement channels for absolute plots [m], if any.
    #[must_use]
    pub fn offset_m(&self) -> Option<f64> {
        match self {
            Self::Release(r) => r.rest_height_m,
            _ => None,
        }
    }

    /// The initial state this excitation imposes, or `None` to use the request's `initial`.
    #[must_use]
    pub fn initial_state(&self, p: &Params) -> Option<[f64; STATES]> {
        let Self::Release(r) = self else {
            return None;
        };
        let d = r
            .displacement_m
            .or_else(|| Some(r.from_height_m? - r.rest_height_m?))?;
        let mut q = [0.0; STATES];
        q[Z_S] = d;
        q[Z_U] = match r.lift {
            Lift::Bench => d,
            // Wheel balance: k_t·z_u = k_s·(z_s − z_u).
            Lift::Body => p.k_s * d / (p.k_s + p.k_t),
        };
        Some(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn release_heights_give_the_paper_displacement_for_both_lifts() {
        let bench = serde_json::from_value::<Excitation>(
            json!({"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37}),
        )
        .unwrap();
        let q = bench.initial_state(&Params::TABLE1).unwrap();
        assert!((q[Z_S] - 0.18).abs() < 1e-12 && (q[Z_U] - 0.18).abs() < 1e-12);
        assert_eq!(bench.offset_m(), Some(0.37));
        let body = serde_json::from_value::<Excitation>(
            json!({"kind": "release", "displacement_m": 0.18, "lift": "body"}),
        )
        .unwrap();
        let q = body.initial_state(&Params::TABLE1).unwrap();
        // z_u(0) = k_s·0.18/(k_s + k_t) = 3.53 mm for Table 1.
        assert!((q[Z_U] - 0.003_529_411_764_705_883).abs() < 1e-15);
        assert_eq!(body.offset_m(), None);
    }
}
