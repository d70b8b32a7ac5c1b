//! How each free parameter is mapped to the unconstrained variable `u` that the solver
//! moves, so that bounds and signs hold without constraints in the solver.
//!
//! - bounded `(lo, hi)`: `p = lo + (hi − lo)·σ(u)`, with `σ` the logistic function;
//! - positive physical parameters without bounds: `p = e^u` (log space);
//! - `offset`, `offset_u`, `t0` and `z0`: `p = u`.
//!
//! Values are in the parameter's own unit (see [`super::parameter`]); `u` is dimensionless
//! for the log and logistic maps.

use super::parameter::FitParam;
use super::spec::FitSpec;

/// How one parameter is mapped to the unconstrained variable the solver moves.
#[derive(Debug, Clone, Copy)]
pub(super) enum Transform {
    Identity,
    Log,
    Logistic(f64, f64),
}

impl Transform {
    pub(super) fn to_value(self, u: f64) -> f64 {
        match self {
            Self::Identity => u,
            Self::Log => u.exp(),
            Self::Logistic(lo, hi) => lo + (hi - lo) / (1.0 + (-u).exp()),
        }
    }

    pub(super) fn to_unconstrained(self, p: f64) -> f64 {
        match self {
            Self::Identity => p,
            Self::Log => p.ln(),
            Self::Logistic(lo, hi) => {
                let s = ((p - lo) / (hi - lo)).clamp(1e-9, 1.0 - 1e-9);
                (s / (1.0 - s)).ln()
            }
        }
    }

    /// dp/du at the value `p`.
    pub(super) fn slope(self, p: f64) -> f64 {
        match self {
            Self::Identity => 1.0,
            Self::Log => p,
            Self::Logistic(lo, hi) => (p - lo) * (hi - p) / (hi - lo),
        }
    }

    /// The transform of every free parameter of `spec`, in its order.
    pub(super) fn of_free(spec: &FitSpec) -> Vec<Self> {
        spec.free.iter().map(|p| Self::of(spec, *p)).collect()
    }

    fn of(spec: &FitSpec, p: FitParam) -> Self {
        match spec.bounds.get(&p) {
            Some(&(lo, hi)) => Self::Logistic(lo, hi),
            None if p.is_positive() => Self::Log,
            None => Self::Identity,
        }
    }
}
