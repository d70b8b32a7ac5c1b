//! Suspension design: the k_s and c_s that give the body mode a target natural frequency
//! and damping ratio, for given masses and tire.
//!
//! The target is met on the exact 2-DOF eigenproblem, not on a 1-DOF approximation: the
//! body mode's `f_natural_hz` (|λ|/2π) and `damping_ratio` (−Re λ/|λ|) from
//! [`super::modal::modal_table`] are driven to the targets by Newton's method on
//! `(ln k_s, ln c_s)` with a finite-difference Jacobian and step halving, started from
//! the 1-DOF estimate (suspension and tire springs in series, `c_s = 2ζ·√(k_s·m_s)`). It
//! stops when both relative errors are below 1e-12. The 1-DOF estimate is reported too,
//! to show how far off it is.

use super::modal::{ModalTable, modal_table};
use super::params::Params;
use serde::Serialize;
use std::f64::consts::PI;

/// k_s and c_s of a design [N/m, N·s/m].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Spring {
    pub k_s: f64,
    pub c_s: f64,
}

/// A finished design.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Design {
    /// The exact solution on the 2-DOF model.
    pub exact: Spring,
    /// The 1-DOF estimate (series springs) the search started from.
    pub one_dof: Spring,
    /// The designed parameter set.
    pub params: Params,
    /// Its modal table: the body mode meets the targets.
    pub modal: ModalTable,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Why no design exists.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// The tire alone is too soft for the target: the body frequency cannot reach it.
    #[error(
        "the tire alone gives the body a lower frequency than the target: raise k_t or lower the target"
    )]
    TireTooSoft,
    /// Newton's method did not converge.
    #[error("no k_s and c_s meet the target on the 2-DOF model")]
    NoSolution,
}

fn body(p: &Params) -> [f64; 2] {
    let t = modal_table(p);
    [t.body.f_natural_hz, t.body.damping_ratio]
}

/// Designs k_s and c_s for `base` (masses and tire; its k_s and c_s are ignored).
///
/// # Errors
/// [`DesignError`] when the target is out of reach.
pub fn design(base: &Params, f_hz: f64, zeta: f64) -> Result<Design, DesignError> {
    let omega2 = (2.0 * PI * f_hz).powi(2);
    let k_eff = base.m_s * omega2;
    if k_eff >= base.k_t {
        return Err(DesignError::TireTooSoft);
    }
    let k0 = k_eff * base.k_t / (base.k_t - k_eff);
    let one_dof = Spring {
        k_s: k0,
        c_s: 2.0 * zeta * (k0 * base.m_s).sqrt(),
    };
    let at = |x: [f64; 2]| Params {
        k_s: x[0].exp(),
        c_s: x[1].exp(),
        ..*base
    };
    let target = [f_hz, zeta];
    let residual = |x: [f64; 2]| {
        let b = body(&at(x));
        [b[0] / target[0] - 1.0, b[1] / target[1] - 1.0]
    };
    let norm = |r: [f64; 2]| r[0].abs().max(r[1].abs());
    let mut x = [one_dof.k_s.ln(), one_dof.c_s.ln()];
    let mut r = residual(x);
    for iteration in 0..100 {
        if !norm(r).is_finite() {
            return Err(DesignError::NoSolution);
        }
        if norm(r) < 1e-12 {
            let params = at(x);
            return Ok(Design {
                exact: Spring {
                    k_s: params.k_s,
                    c_s: params.c_s,
                },
                one_dof,
                params,
                modal: modal_table(&params),
                iterations: iteration,
            });
        }
        let h = 1e-7;
        let column = |i: usize| {
            let mut y = x;
            y[i] += h;
            let ry = residual(y);
            [(ry[0] - r[0]) / h, (ry[1] - r[1]) / h]
        };
        let (c0, c1) = (column(0), column(1));
        let det = c0[0] * c1[1] - c1[0] * c0[1];
        if det == 0.0 || !det.is_finite() {
            return Err(DesignError::NoSolution);
        }
        let dx = [
            -(r[0] * c1[1] - c1[0] * r[1]) / det,
            -(c0[0] * r[1] - r[0] * c0[1]) / det,
        ];
        // Step halving keeps the search where the residual falls.
        let mut step = 1.0;
        loop {
            let y = [x[0] + step * dx[0], x[1] + step * dx[1]];
            let ry = residual(y);
            if norm(ry) < norm(r) || step < 1e-6 {
                x = y;
                r = ry;
                break;
            }
            step /= 2.0;
        }
    }
    Err(DesignError::NoSolution)
}

/// A bench without its suspension (`k_s`, `c_s` unused) and the body mode wanted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignTarget {
    pub base: Params,
    /// Natural frequency of the body mode [Hz].
    pub f_hz: f64,
    /// Damping ratio of the body mode.
    pub zeta: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_design_whose_search_leaves_the_finite_numbers_ends() {
        // Found by fuzzing `POST /design`: with a soft tire (k_t = 200 N/m) Newton's
        // method took k_s past f64::MAX, and the eigenvalues of that matrix never
        // returned. It runs on a thread here so that a regression fails instead of
        // hanging the tests.
        let base = Params {
            k_t: 200.0,
            ..Params::TABLE1
        };
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(design(&base, 1.5, 0.3));
        });
        let outcome = rx
            .recv_timeout(std::time::Duration::from_secs(30))
            .expect("the design returns");
        match outcome {
            Ok(d) => {
                let t = modal_table(&d.params);
                assert!((t.body.f_natural_hz - 1.5).abs() < 1e-9, "{t:?}");
            }
            Err(e) => assert_eq!(e, DesignError::NoSolution),
        }
    }

    #[test]
    fn one_hertz_and_zeta_0_3_on_the_bench_are_met_on_the_exact_modal_table() {
        let d = design(&Params::TABLE1, 1.0, 0.3).unwrap();
        assert!((d.modal.body.f_natural_hz - 1.0).abs() < 1e-9);
        assert!((d.modal.body.damping_ratio - 0.3).abs() < 1e-9);
        // The 1-DOF estimate is close but not exact.
        assert!(d.one_dof.k_s != d.exact.k_s);
        assert!((d.one_dof.k_s / d.exact.k_s - 1.0).abs() < 0.1);
    }

    #[test]
    fn a_target_the_tire_cannot_carry_is_refused() {
        assert_eq!(
            design(&Params::TABLE1, 30.0, 0.3).unwrap_err(),
            DesignError::TireTooSoft
        );
    }
}
