//! Initial states: the `initial` of a request, and the state a `release` imposes from its
//! readings (held and rest heights, or a displacement).
//!
//! States are `[z_u, v_u, z_s, v_s]`, deviations from static equilibrium [m, m/s]. A
//! release of `d` above equilibrium starts at rest with `z_s = d` and
//! `z_u = k_s·d/(k_s + k_t)` (`body` lift, the wheel in balance) or `z_u = d` (`bench`
//! lift). A bench lift stretches the tire by `d`: past its static deflection
//! `(m_s + m_u)·g/k_t` a linear tire would pull on the road, which only the model with
//! tire lift-off can release ([`check_release_lift`]).

use super::kinds::{Excitation, Lift};
use super::validate::MAX_DISPLACEMENT_M;
use crate::model::params::Params;
use crate::model::terms::Terms;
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

/// Refuses, at `pointer`, a release of `displacement_m` [m] with `lift` whose tire would
/// pull on the road at t = 0 in a model without tire lift-off: a `bench` lift beyond the
/// tire's static deflection. (A `body` lift starts with the wheel in balance.)
pub fn check_release_lift(
    pointer: &str,
    lift: Lift,
    displacement_m: f64,
    p: &Params,
    terms: &Terms,
    check: &mut Checker,
) {
    if lift != Lift::Bench || terms.lift_off {
        return;
    }
    // At rest at t = 0 with z_r = 0, the tire carries its static load less k_t·z_u.
    let contact_n = p.static_tire_load_n() - p.k_t * displacement_m;
    if contact_n < 0.0 {
        check.push(
            pointer,
            format!(
                "with `lift: bench` both masses start {:.1} mm up, stretching the tire past its \
                 {:.2} mm static deflection: a linear tire would pull on the road with {:.0} N at \
                 t = 0. Use `lift: body` (the body raised with the wheel in balance, as the \
                 paper's bench is released), or add `lift_off: true` to the parameters so that \
                 the tire may leave the road",
                displacement_m * 1e3,
                p.tire_static_deflection_m() * 1e3,
                -contact_n
            ),
        );
    }
}

impl Excitation {
    /// Refuses a release whose start the model cannot hold ([`check_release_lift`]), at
    /// `{pointer}/lift`.
    pub fn check_start_into(&self, pointer: &str, p: &Params, terms: &Terms, check: &mut Checker) {
        if let (Self::Release(r), Some(q)) = (self, self.initial_state(p)) {
            check_release_lift(&format!("{pointer}/lift"), r.lift, q[Z_S], p, terms, check);
        }
    }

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
            json!({"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37, "lift": "bench"}),
        )
        .unwrap();
        let q = bench.initial_state(&Params::TABLE1).unwrap();
        assert!((q[Z_S] - 0.18).abs() < 1e-12 && (q[Z_U] - 0.18).abs() < 1e-12);
        assert_eq!(bench.offset_m(), Some(0.37));
        let body = serde_json::from_value::<Excitation>(
            json!({"kind": "release", "displacement_m": 0.18}),
        )
        .unwrap();
        let q = body.initial_state(&Params::TABLE1).unwrap();
        // z_u(0) = k_s·0.18/(k_s + k_t) = 3.53 mm for Table 1.
        assert!((q[Z_U] - 0.003_529_411_764_705_883).abs() < 1e-15);
        assert_eq!(body.offset_m(), None);
    }

    fn release(d: f64, lift: Lift) -> Excitation {
        Excitation::Release(super::super::Release {
            from_height_m: None,
            rest_height_m: None,
            displacement_m: Some(d),
            lift,
        })
    }

    fn refusals(e: &Excitation, terms: &Terms) -> Vec<String> {
        let mut check = Checker::new();
        e.check_start_into("/excitation", &Params::TABLE1, terms, &mut check);
        check
            .finish(())
            .err()
            .map(|e| e.errors.into_iter().map(|f| f.pointer).collect())
            .unwrap_or_default()
    }

    #[test]
    fn a_bench_lift_past_the_tires_static_deflection_needs_lift_off() {
        // Table 1: (1.6 + 0.6)·g/10 000 = 2.157 mm of static tire deflection.
        let lifted = Terms {
            lift_off: true,
            ..Terms::NONE
        };
        assert_eq!(
            refusals(&release(0.18, Lift::Bench), &Terms::NONE),
            ["/excitation/lift"]
        );
        assert_eq!(
            refusals(&release(0.0022, Lift::Bench), &Terms::NONE),
            ["/excitation/lift"]
        );
        for (e, terms) in [
            (release(0.18, Lift::Bench), &lifted),
            (release(0.0021, Lift::Bench), &Terms::NONE),
            (release(-0.18, Lift::Bench), &Terms::NONE),
            (release(0.18, Lift::Body), &Terms::NONE),
            (Excitation::None, &Terms::NONE),
        ] {
            assert!(refusals(&e, terms).is_empty(), "{e:?}");
        }
    }
}
