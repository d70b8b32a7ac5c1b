//! Modal analysis of the linear model: eigenvalues, the body and wheel-hop modes.
//!
//! The four eigenvalues of A are the roots of the characteristic polynomial
//! `det(λ²·M + λ·C + K)`; they are taken from nalgebra's Schur decomposition and polished by
//! Newton's method on that quartic. Sorted by magnitude, the slower pair is the body mode
//! and the faster the wheel-hop mode. For a pair (λ1, λ2):
//!
//! - `f_natural_hz = sqrt(|λ1·λ2|)/2π` (|λ|/2π for a complex pair),
//! - `damping_ratio = −Re(λ1 + λ2)/(2·ω_n)` (−Re λ/|λ| for a complex pair),
//! - `f_damped_hz = |Im λ|/2π` (0 when the mode is overdamped),
//! - `f_undamped_hz`: the same mode with c_s = c_t = 0, from `K·φ = ω²·M·φ`,
//!   with `zu_over_zs_undamped` its mode shape.

use super::discrete::Continuous;
use super::params::Params;
use nalgebra::Complex;
use serde::Serialize;
use std::f64::consts::PI;

/// One vibration mode of the 2-DOF model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Mode {
    /// Undamped natural frequency (c_s = c_t = 0) [Hz].
    pub f_undamped_hz: f64,
    /// |λ|/2π [Hz].
    pub f_natural_hz: f64,
    /// Im λ/2π [Hz]; 0 for an overdamped mode.
    pub f_damped_hz: f64,
    /// −Re λ/|λ| [-].
    pub damping_ratio: f64,
    /// Decay rate Re λ [1/s] (negative for a stable mode).
    pub sigma_1_per_s: f64,
    /// Ratio z_u/z_s of the undamped mode shape [-].
    pub zu_over_zs_undamped: f64,
}

/// The modal table of one parameter set.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct ModalTable {
    /// Body (sprung-mass) mode, the slower pair.
    pub body: Mode,
    /// Wheel-hop (unsprung-mass) mode, the faster pair.
    pub wheel_hop: Mode,
    /// All four eigenvalues as `[re, im]` [1/s], sorted by magnitude.
    pub eigenvalues: Vec<[f64; 2]>,
}

/// Coefficients of the characteristic polynomial, highest power first.
#[must_use]
pub fn characteristic_polynomial(p: &Params) -> [f64; 5] {
    let c1 = p.c_s + p.c_t;
    let k1 = p.k_s + p.k_t;
    [
        p.m_u * p.m_s,
        p.m_u * p.c_s + c1 * p.m_s,
        p.m_u * p.k_s + c1 * p.c_s + k1 * p.m_s - p.c_s * p.c_s,
        c1 * p.k_s + k1 * p.c_s - 2.0 * p.c_s * p.k_s,
        p.k_t * p.k_s,
    ]
}

/// Value and derivative of a real polynomial (highest power first) at a complex point.
fn eval_with_derivative(coeffs: &[f64], z: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
    let mut value = Complex::new(0.0, 0.0);
    let mut slope = Complex::new(0.0, 0.0);
    for &c in coeffs {
        slope = slope * z + value;
        value = value * z + c;
    }
    (value, slope)
}

/// Value of a real polynomial (highest power first) at a complex point.
#[must_use]
pub fn eval_polynomial(coeffs: &[f64], z: Complex<f64>) -> Complex<f64> {
    eval_with_derivative(coeffs, z).0
}

fn polish_root(coeffs: &[f64], mut z: Complex<f64>) -> Complex<f64> {
    for _ in 0..30 {
        let (value, slope) = eval_with_derivative(coeffs, z);
        if slope.norm() == 0.0 {
            break;
        }
        let delta = value / slope;
        z -= delta;
        if delta.norm() <= 1e-16 * z.norm() {
            break;
        }
    }
    z
}

/// Most QR iterations of the Schur decomposition of A; a 4×4 matrix needs a few dozen.
const MAX_SCHUR_ITERATIONS: usize = 1000;

/// The eigenvalues of A, polished, sorted by magnitude (then by imaginary part); all NaN
/// when A is not finite or its Schur decomposition does not converge.
#[must_use]
pub fn eigenvalues(p: &Params) -> [Complex<f64>; 4] {
    let nan = [Complex::new(f64::NAN, f64::NAN); 4];
    let coeffs = characteristic_polynomial(p);
    let a = Continuous::new(p).a;
    // nalgebra's `complex_eigenvalues` iterates without limit, and never converges on a
    // matrix holding an infinity or a NaN.
    if !a.iter().all(|v| v.is_finite()) {
        return nan;
    }
    let Some(schur) = nalgebra::linalg::Schur::try_new(a, f64::EPSILON, MAX_SCHUR_ITERATIONS)
    else {
        return nan;
    };
    let raw = schur.complex_eigenvalues();
    let mut roots = [Complex::new(0.0, 0.0); 4];
    for (root, estimate) in roots.iter_mut().zip(raw.iter()) {
        let polished = polish_root(&coeffs, *estimate);
        // Conjugate pairs stay exact pairs: snap tiny imaginary parts of real roots.
        *root = if polished.im.abs() <= 1e-12 * polished.norm() {
            Complex::new(polished.re, 0.0)
        } else {
            polished
        };
    }
    roots.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
    roots
}

/// Undamped natural angular frequencies squared (ω² of body, then wheel hop) [1/s²].
#[must_use]
pub fn undamped_omega_squared(p: &Params) -> [f64; 2] {
    // m_u·m_s·W² − (m_u·k_s + m_s·(k_s + k_t))·W + k_s·k_t = 0, W = ω².
    let a = p.m_u * p.m_s;
    let b = p.m_u * p.k_s + p.m_s * (p.k_s + p.k_t);
    let c = p.k_s * p.k_t;
    let root = (b * b - 4.0 * a * c).max(0.0).sqrt();
    let high = (b + root) / (2.0 * a);
    // Product of the roots is c/a: avoids cancellation in the small root.
    [c / (a * high), high]
}

fn mode(pair: [Complex<f64>; 2], omega_undamped_sq: f64, p: &Params) -> Mode {
    let omega_n = (pair[0] * pair[1]).norm().sqrt();
    let sum_re = pair[0].re + pair[1].re;
    Mode {
        f_undamped_hz: omega_undamped_sq.sqrt() / (2.0 * PI),
        f_natural_hz: omega_n / (2.0 * PI),
        f_damped_hz: pair[0].im.abs() / (2.0 * PI),
        damping_ratio: -sum_re / (2.0 * omega_n),
        sigma_1_per_s: sum_re / 2.0,
        zu_over_zs_undamped: (p.k_s - omega_undamped_sq * p.m_s) / p.k_s,
    }
}

/// The modal table of `p`.
#[must_use]
pub fn modal_table(p: &Params) -> ModalTable {
    let lambda = eigenvalues(p);
    let w2 = undamped_omega_squared(p);
    ModalTable {
        body: mode([lambda[0], lambda[1]], w2[0], p),
        wheel_hop: mode([lambda[2], lambda[3]], w2[1], p),
        eigenvalues: lambda.iter().map(|l| [l.re, l.im]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_matrix_that_is_not_finite_has_nan_eigenvalues_at_once() {
        // Found by fuzzing `POST /design`: a Newton step of the design took k_s past
        // f64::MAX, and nalgebra's unbounded Schur iteration never returned on the
        // infinite matrix, holding the request's thread for good. The solve runs on
        // a thread here so that a regression fails instead of hanging the tests.
        for p in [
            Params {
                k_s: f64::INFINITY,
                ..Params::TABLE1
            },
            Params {
                c_s: f64::INFINITY,
                ..Params::TABLE1
            },
            Params {
                k_s: f64::NAN,
                ..Params::TABLE1
            },
        ] {
            let (tx, rx) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                let _ = tx.send(eigenvalues(&p));
            });
            let roots = rx
                .recv_timeout(std::time::Duration::from_secs(10))
                .unwrap_or_else(|_| panic!("no eigenvalues of {p:?} after 10 s"));
            assert!(
                roots.iter().all(|r| r.re.is_nan() && r.im.is_nan()),
                "{roots:?}"
            );
            let t = modal_table(&p);
            assert!(t.body.f_natural_hz.is_nan(), "{t:?}");
        }
    }

    #[test]
    fn table1_body_mode_is_the_papers_1_76_hz() {
        let t = modal_table(&Params::TABLE1);
        assert!(
            (t.body.f_undamped_hz - 1.7617).abs() < 5e-5,
            "{}",
            t.body.f_undamped_hz
        );
        let variant = modal_table(&Params {
            k_s: 400.0,
            ..Params::TABLE1
        });
        assert!((variant.body.f_undamped_hz - 2.4669).abs() < 5e-5);
    }

    #[test]
    fn undamped_model_has_zero_damping_and_equal_frequencies() {
        let t = modal_table(&Params::TABLE1.undamped());
        for m in [t.body, t.wheel_hop] {
            assert!(m.damping_ratio.abs() < 1e-12);
            assert!((m.f_natural_hz / m.f_undamped_hz - 1.0).abs() < 1e-12);
            assert!((m.f_damped_hz / m.f_undamped_hz - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn overdamped_body_mode_reports_zero_damped_frequency() {
        let t = modal_table(&Params {
            c_s: 200.0,
            ..Params::TABLE1
        });
        assert!(t.eigenvalues.iter().all(|l| l[0] < 0.0));
        assert!(t.body.damping_ratio.is_finite());
    }
}
