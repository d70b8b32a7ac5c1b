//! The force law of the bench model: the linear 2-DOF forces plus the nonlinear
//! [`Terms`] that are on. The adaptive integrator ([`super::nonlinear`]) and the derived
//! channels of a run ([`super::channels`]) both read it, so a run's accelerations, tire
//! force and `contact` are those it was integrated with.
//!
//! - **Coulomb friction** of the linear bearings on the guide rods, `f_c_s` on the sprung
//!   mass and `f_c_u` on the unsprung mass [N], acting against each mass's *absolute*
//!   velocity (the rods are fixed to the frame). It is regularised as
//!   `F = −f_c·tanh(v / v_ε)` with `v_ε` = [`FRICTION_V_EPS_M_S`] = 0.1 mm/s. Why not a
//!   switching stick-slip model: the tanh law is smooth, so the adaptive integrator's error
//!   control stays valid and needs no event location, it is strictly dissipative
//!   (`F·v ≤ 0`, so energy can only fall), and it is differentiable in `f_c`, which the
//!   parameter fit needs. Its price is creep: a "stuck" mass still moves at most `v_ε`
//!   (0.1 mm/s) towards equilibrium, so it stops inside the dead band `|x| ≤ f_c/k` rather
//!   than at its edge. Away from stick the force is within 1e-4 of `f_c` once `|v| > 5·v_ε`.
//! - **Tire lift-off**: the tire only pushes. With the static load `W = (m_s + m_u)·g` and
//!   the linear dynamic tire force `F_t = k_t·(z_r − z_u) + c_t·(ż_r − v_u)`, the total
//!   contact force is `max(0, W + F_t)`, so the dynamic force is clipped at `−W` and the
//!   wheel flies when it would pull. The `contact` channel is 1 on the road, 0 in flight.
//! - **Bump stops**: suspension travel `z_s − z_u` (from static equilibrium) is limited to
//!   `[−compression_m, extension_m]`; beyond a limit a contact spring of stiffness `k_n_m`
//!   acts on the excess (a linear, undamped stop).
//!
//! Positions are deviations from static equilibrium [m], velocities in m/s, forces in N;
//! gravity enters only through `W` in the lift-off law.

use super::params::{Params, STANDARD_GRAVITY};
use super::terms::{BumpStop, Terms};
use super::{STATES, V_S, V_U, Z_S, Z_U};

/// Velocity scale of the friction regularisation `tanh(v / v_ε)` [m/s].
pub const FRICTION_V_EPS_M_S: f64 = 1e-4;

/// Forces and accelerations of one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Unsprung acceleration [m/s²].
    pub a_u: f64,
    /// Sprung acceleration [m/s²].
    pub a_s: f64,
    /// Dynamic tire force, positive in compression, clipped at −W with lift-off [N].
    pub tire_force: f64,
    /// Whether the tire touches the road.
    pub contact: bool,
}

/// Friction force on a mass moving at `v` [N].
#[inline]
#[must_use]
pub fn coulomb(f_c: f64, v: f64) -> f64 {
    if f_c == 0.0 {
        0.0
    } else {
        -f_c * tanh(v * (1.0 / FRICTION_V_EPS_M_S))
    }
}

/// `tanh x` from a single `exp`, within 3e-16 of the library's: the friction law only
/// needs it to absolute precision, and this is its hot path.
#[inline]
fn tanh(x: f64) -> f64 {
    let a = x.abs();
    // e^(−40) is below half an ulp of 1: tanh rounds to ±1 from here on.
    if a >= 20.0 {
        return 1f64.copysign(x);
    }
    let e = (-2.0 * a).exp();
    ((1.0 - e) / (1.0 + e)).copysign(x)
}

/// Force of the bump stops at suspension travel `travel` (positive extension), with the
/// sign of a spring between the masses [N].
#[inline]
fn bump_force(stop: Option<&BumpStop>, travel: f64) -> f64 {
    match stop {
        Some(b) if travel > b.extension_m => b.k_n_m * (travel - b.extension_m),
        Some(b) if travel < -b.compression_m => b.k_n_m * (travel + b.compression_m),
        _ => 0.0,
    }
}

/// The model's force law for one parameter set and set of terms, with what every
/// evaluation needs worked out once (reciprocal masses, the static load).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceLaw {
    p: Params,
    terms: Terms,
    inv_m_u: f64,
    inv_m_s: f64,
    /// Static load on the tire (m_s + m_u)·g [N].
    weight: f64,
}

impl ForceLaw {
    #[must_use]
    pub fn new(p: &Params, terms: &Terms) -> Self {
        Self {
            p: *p,
            terms: *terms,
            inv_m_u: 1.0 / p.m_u,
            inv_m_s: 1.0 / p.m_s,
            weight: (p.m_s + p.m_u) * STANDARD_GRAVITY,
        }
    }

    /// The right-hand side at state `q` with road `z_r`, `ż_r`.
    #[inline]
    #[must_use]
    pub fn evaluate(&self, q: &[f64; STATES], z_r: f64, z_r_dot: f64) -> Evaluation {
        let (p, terms) = (&self.p, &self.terms);
        let travel = q[Z_S] - q[Z_U];
        let suspension = p.k_s * travel
            + p.c_s * (q[V_S] - q[V_U])
            + bump_force(terms.bump_stop.as_ref(), travel);
        let linear_tire = p.k_t * (z_r - q[Z_U]) + p.c_t * (z_r_dot - q[V_U]);
        let (tire_force, contact) = if terms.lift_off && linear_tire <= -self.weight {
            (-self.weight, false)
        } else {
            (linear_tire, true)
        };
        Evaluation {
            a_u: (suspension + tire_force + coulomb(terms.f_c_u, q[V_U])) * self.inv_m_u,
            a_s: (coulomb(terms.f_c_s, q[V_S]) - suspension) * self.inv_m_s,
            tire_force,
            contact,
        }
    }
}

/// Mechanical energy of the unforced system (`z_r = 0`) [J]: kinetic energy, the
/// suspension and bump-stop springs, and the tire's potential including the work against
/// the static load once the wheel is off the road.
#[must_use]
pub fn energy(p: &Params, terms: &Terms, q: &[f64; STATES]) -> f64 {
    let travel = q[Z_S] - q[Z_U];
    let kinetic = 0.5 * (p.m_u * q[V_U] * q[V_U] + p.m_s * q[V_S] * q[V_S]);
    let suspension = 0.5 * p.k_s * travel * travel;
    let stop = terms.bump_stop.map_or(0.0, |b| {
        let excess = (travel - b.extension_m).max(0.0) + (-b.compression_m - travel).max(0.0);
        0.5 * b.k_n_m * excess * excess
    });
    let z_u = q[Z_U];
    let lift = (p.m_s + p.m_u) * STANDARD_GRAVITY / p.k_t;
    let tire = if terms.lift_off && z_u > lift {
        // Continuous with ½·k_t·z_u² at z_u = lift, slope W beyond it.
        p.k_t * lift * (z_u - lift) + 0.5 * p.k_t * lift * lift
    } else {
        0.5 * p.k_t * z_u * z_u
    };
    kinetic + suspension + stop + tire
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_friction_law_tanh_agrees_with_the_library_one() {
        let worst = (-300_000..=300_000)
            .map(|i| f64::from(i) * 1e-4)
            .map(|x| (tanh(x) - x.tanh()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 3e-16, "{worst}");
        assert_eq!(tanh(-1e300), -1.0);
        assert!(tanh(f64::NAN).is_nan());
    }
}
