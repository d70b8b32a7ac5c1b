//! Exact discretisation of the linear model with a first-order hold on the road input.
//!
//! For a step `h = 1/sample_rate_hz` the road input is taken as linear between samples
//! (what `scipy.signal.lsim` does by default). With
//!
//! ```text
//! E = expm([[A·h, B·h, 0], [0, 0, 1], [0, 0, 0]])          (6×6)
//! Φ = E[0..4, 0..4],   Γ1 = E[0..4, 5],   Γ0 = E[0..4, 4] − Γ1
//! q[k+1] = Φ·q[k] + Γ0·z_r[k] + Γ1·z_r[k+1]
//! ```
//!
//! the update is exact for piecewise-linear `z_r`, and exact for free responses. Tire damping
//! adds the road velocity, which is constant over a step under this hold,
//! `ż_r = (z_r[k+1] − z_r[k])·sample_rate_hz`; since its input vector is `(c_t/k_t)·B`, its
//! effect folds into Γ0 and Γ1 and the update keeps the same form.

use super::STATES;
use super::params::Params;
use nalgebra::{SMatrix, SVector};

/// Continuous-time system matrix and input vectors of the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Continuous {
    /// System matrix A [1/s, 1/s²] in the state order `[z_u, v_u, z_s, v_s]`.
    pub a: SMatrix<f64, STATES, STATES>,
    /// Road displacement input vector B = `[0, k_t/m_u, 0, 0]` [1/s²].
    pub b: SVector<f64, STATES>,
    /// Road velocity input vector `[0, c_t/m_u, 0, 0]` [1/s].
    pub b_dot: SVector<f64, STATES>,
}

impl Continuous {
    #[must_use]
    pub fn new(p: &Params) -> Self {
        let Params {
            m_s,
            m_u,
            k_s,
            c_s,
            k_t,
            c_t,
        } = *p;
        #[rustfmt::skip]
        let a = SMatrix::<f64, STATES, STATES>::new(
            0.0,               1.0,                0.0,        0.0,
            -(k_s + k_t) / m_u, -(c_s + c_t) / m_u, k_s / m_u,  c_s / m_u,
            0.0,               0.0,                0.0,        1.0,
            k_s / m_s,         c_s / m_s,          -k_s / m_s, -c_s / m_s,
        );
        Self {
            a,
            b: SVector::<f64, STATES>::new(0.0, k_t / m_u, 0.0, 0.0),
            b_dot: SVector::<f64, STATES>::new(0.0, c_t / m_u, 0.0, 0.0),
        }
    }

    /// State derivative `A·q + B·z_r + B_dot·ż_r`.
    #[must_use]
    pub fn derivative(
        &self,
        q: &SVector<f64, STATES>,
        z_r: f64,
        z_r_dot: f64,
    ) -> SVector<f64, STATES> {
        self.a * q + self.b * z_r + self.b_dot * z_r_dot
    }
}

/// The discrete first-order-hold update for one parameter set and one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discrete {
    /// State transition Φ = e^{A·h}.
    pub phi: SMatrix<f64, STATES, STATES>,
    /// Weight of `z_r[k]` in `q[k+1]`.
    pub gamma0: SVector<f64, STATES>,
    /// Weight of `z_r[k+1]` in `q[k+1]`.
    pub gamma1: SVector<f64, STATES>,
    /// Step h [s].
    pub step_s: f64,
}

impl Discrete {
    /// Discretises the model for a step of `step_s` seconds (> 0, finite).
    #[must_use]
    pub fn new(p: &Params, step_s: f64) -> Self {
        let sys = Continuous::new(p);
        let mut m = SMatrix::<f64, 6, 6>::zeros();
        m.fixed_view_mut::<STATES, STATES>(0, 0)
            .copy_from(&(sys.a * step_s));
        m.fixed_view_mut::<STATES, 1>(0, STATES)
            .copy_from(&(sys.b * step_s));
        m[(STATES, STATES + 1)] = 1.0;
        let e = m.exp();
        let phi: SMatrix<f64, STATES, STATES> = e.fixed_view::<STATES, STATES>(0, 0).into();
        let gamma1: SVector<f64, STATES> = e.fixed_view::<STATES, 1>(0, STATES + 1).into();
        let gamma_zoh: SVector<f64, STATES> = e.fixed_view::<STATES, 1>(0, STATES).into();
        let mut gamma0 = gamma_zoh - gamma1;
        let mut gamma1 = gamma1;
        if p.c_t > 0.0 {
            // ż_r is a zero-order-held input over the step with input vector (c_t/k_t)·B.
            let velocity_weight = gamma_zoh * (p.c_t / p.k_t / step_s);
            gamma0 -= velocity_weight;
            gamma1 += velocity_weight;
        }
        Self {
            phi,
            gamma0,
            gamma1,
            step_s,
        }
    }

    /// One update: `Φ·q + Γ0·u0 + Γ1·u1`.
    #[must_use]
    pub fn step(&self, q: &SVector<f64, STATES>, u0: f64, u1: f64) -> SVector<f64, STATES> {
        self.phi * q + self.gamma0 * u0 + self.gamma1 * u1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_of_a_zero_step_is_identity() {
        let d = Discrete::new(&Params::TABLE1, 1e-12);
        let err = (d.phi - SMatrix::<f64, 4, 4>::identity()).abs().max();
        assert!(err < 1e-6, "{err}");
    }

    #[test]
    fn static_road_offset_is_a_fixed_point() {
        // A constant road height u must leave the equilibrium q = [u, 0, u, 0] unchanged.
        let p = Params {
            c_t: 3.0,
            ..Params::TABLE1
        };
        let d = Discrete::new(&p, 1e-3);
        let q = SVector::<f64, 4>::new(0.01, 0.0, 0.01, 0.0);
        let next = d.step(&q, 0.01, 0.01);
        assert!((next - q).abs().max() < 1e-15);
    }
}
