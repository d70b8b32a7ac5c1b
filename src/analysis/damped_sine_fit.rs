//! Least-squares fit of a damped sine to a free decay (Levenberg–Marquardt).
//!
//! Model, with t' = t − t_release and ω_n = 2πf_n, ω_d = ω_n·√(1 − ζ²):
//!
//! z(t) = offset + A·e^{−ζω_n t'}·cos(ω_d t' + φ)
//!
//! The five parameters (f_n (Hz), ζ, A (m), φ (rad), offset (m)) are fitted by
//! Levenberg–Marquardt with Marquardt's diagonal scaling and the analytic Jacobian. The
//! start is (f_n, ζ) from the log decrement or the spectrum, with (A, φ, offset) from the
//! linear least-squares problem those two leave. Steps must keep f_n > 0 and 0 ≤ ζ < 1.
//! The iteration stops when a Gauss–Newton step changes no parameter by more than 10⁻¹⁰
//! of its size (φ: 10⁻¹⁰ rad; offset: 10⁻¹⁰·(|A| + |offset|)), when an accepted step
//! lowers the SSR by less than 10⁻¹² of it, after 200 iterations, or when no step
//! lowers the SSR even with a damping of 10¹². That last case is a convergence at the
//! noise floor when the undamped Gauss–Newton step at the current point promises a
//! reduction δᵀJᵀr of at most (10⁻³)²·σ² (σ² = SSR/(n − 5)): δᵀJᵀr/σ² is the squared
//! length of the step in standard errors, so what is left to do moves no parameter by a
//! thousandth of its uncertainty (and lowers the SSR by a relative 10⁻⁶/(n − 5) at most):
//! the fit has converged, and the trial steps failed only because a reduction that small
//! drowns in the rounding of the SSR. Otherwise the fit stalled (not converged). Standard errors are the square
//! roots of the diagonal of σ²·(JᵀJ)⁻¹, σ² = SSR/(n − 5), at the solution.
//! A is reported positive (a sign flip moves φ by 180°) and φ in (−180°, 180°].
//! A record longer than [`MAX_FIT_POINTS`] is thinned by an even stride first
//! (`samples_used` says how many points were fitted).

use std::f64::consts::{PI, TAU};

use nalgebra::{SMatrix, SVector};
use serde::Serialize;

use super::finite;
use super::lsq::fit_linear;

type Params = SVector<f64, 5>;
const MAX_ITERATIONS: usize = 200;
const MAX_DAMPING: f64 = 1e12;
/// Length, in standard errors, of the remaining Gauss–Newton step below which a fit that
/// cannot lower its SSR any more has converged (see [`Termination::NoiseFloor`]).
pub const NOISE_FLOOR_STEP: f64 = 1e-3;

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// The Gauss–Newton step became negligible (converged).
    SmallStep,
    /// The SSR stopped decreasing (converged).
    SmallImprovement,
    /// No step lowered the SSR, and the Gauss–Newton step would move the parameters by
    /// less than [`NOISE_FLOOR_STEP`] of their standard errors (converged).
    NoiseFloor,
    /// The iteration limit was reached.
    IterationLimit,
    /// No step lowered the SSR although the Gauss–Newton step promised a real reduction.
    Stalled,
}

/// The fitted damped sine.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DampedSineFit {
    /// f_n (Hz).
    pub natural_frequency_hz: f64,
    pub natural_frequency_se_hz: Option<f64>,
    /// ζ.
    pub damping_ratio: f64,
    pub damping_ratio_se: Option<f64>,
    /// f_n·√(1 − ζ²) (Hz).
    pub damped_frequency_hz: f64,
    /// A, the envelope at t' = 0 (m).
    pub amplitude_m: f64,
    pub amplitude_se_m: Option<f64>,
    /// φ (deg).
    pub phase_deg: f64,
    pub phase_se_deg: Option<f64>,
    /// The level the decay settles to (m).
    pub offset_m: f64,
    pub offset_se_m: Option<f64>,
    /// t_release, the origin of t' (s).
    pub time_origin_s: f64,
    /// Samples in the fit.
    pub samples_used: usize,
    /// √(SSR/n) (m).
    pub residual_rms_m: f64,
    /// Accepted or final iterations.
    pub iterations: usize,
    /// `true` for [`Termination::SmallStep`], [`Termination::SmallImprovement`] and
    /// [`Termination::NoiseFloor`].
    pub converged: bool,
    pub termination: Termination,
}

/// Model value and its gradient with respect to (f_n, ζ, A, φ, offset) at t' = `tau`.
fn model(p: &Params, tau: f64) -> (f64, [f64; 5]) {
    let (f, zeta, amp, phi) = (p[0], p[1], p[2], p[3]);
    let omega = TAU * f;
    let s = (1.0 - zeta * zeta).sqrt();
    let envelope = (-zeta * omega * tau).exp();
    let (sin, cos) = (omega * s * tau + phi).sin_cos();
    let wave = envelope * cos;
    let d_omega = -amp * tau * envelope * (zeta * cos + s * sin);
    let d_zeta = -amp * omega * tau * envelope * (cos - zeta / s * sin);
    (
        p[4] + amp * wave,
        [TAU * d_omega, d_zeta, wave, -amp * envelope * sin, 1.0],
    )
}

fn ssr(p: &Params, tau: &[f64], z: &[f64]) -> f64 {
    tau.iter()
        .zip(z)
        .map(|(&t, &y)| (y - model(p, t).0).powi(2))
        .sum()
}

/// JᵀJ, Jᵀr and SSR at `p` (r = z − model).
fn normal_equations(p: &Params, tau: &[f64], z: &[f64]) -> (SMatrix<f64, 5, 5>, Params, f64) {
    let mut jtj = SMatrix::<f64, 5, 5>::zeros();
    let mut jtr = Params::zeros();
    let mut sum = 0.0;
    for (&t, &y) in tau.iter().zip(z) {
        let (m, g) = model(p, t);
        let g = Params::from(g);
        let r = y - m;
        jtj += g * g.transpose();
        jtr += g * r;
        sum += r * r;
    }
    (jtj, jtr, sum)
}

fn admissible(p: &Params) -> bool {
    p.iter().all(|v| v.is_finite()) && p[0] > 0.0 && (0.0..1.0).contains(&p[1])
}

fn negligible(step: &Params, p: &Params) -> bool {
    const TOL: f64 = 1e-10;
    step[0].abs() <= TOL * p[0].abs()
        && step[1].abs() <= TOL * p[1].abs().max(1e-6)
        && step[2].abs() <= TOL * p[2].abs()
        && step[3].abs() <= TOL
        && step[4].abs() <= TOL * (p[2].abs() + p[4].abs())
}

/// Whether the fit sits at its noise floor: the Gauss–Newton step δ = (JᵀJ)⁻¹Jᵀr at the
/// current point would lower the SSR by δᵀJᵀr ≤ [`NOISE_FLOOR_STEP`]²·σ², σ² = SSR/(n − 5).
/// Since the covariance is σ²·(JᵀJ)⁻¹, δᵀJᵀr/σ² = δᵀ·Cov⁻¹·δ is the squared length of the
/// step measured in standard errors: the remaining step is then below a thousandth of the
/// parameters' uncertainty: statistically nothing is left to gain.
fn at_noise_floor(jtj: &SMatrix<f64, 5, 5>, jtr: &Params, ssr: f64, n: usize) -> bool {
    let Some(step) = jtj.cholesky().map(|c| c.solve(jtr)) else {
        return false;
    };
    let variance = ssr / (n - 5) as f64;
    let predicted = step.dot(jtr);
    predicted.is_finite() && predicted <= NOISE_FLOOR_STEP * NOISE_FLOOR_STEP * variance
}

/// (A, φ, offset) that best fit (t', z) for fixed f_n and ζ.
fn linear_start(tau: &[f64], z: &[f64], f: f64, zeta: f64) -> Option<Params> {
    let omega = TAU * f;
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let fit = fit_linear::<3>(tau.len(), |i| {
        let e = (-zeta * omega * tau[i]).exp();
        let (s, c) = (omega_d * tau[i]).sin_cos();
        ([e * c, e * s, 1.0], z[i])
    })?;
    let [a, b, offset] = fit.coefficients;
    // a·cos + b·sin = A·cos(θ + φ) with A cos φ = a, −A sin φ = b.
    Some(Params::new(f, zeta, a.hypot(b), (-b).atan2(a), offset))
}

/// Fits the model to samples (t, z) with time origin `origin` (s), starting from natural
/// frequency `f_start` (Hz) and damping ratio `zeta_start`. `None` with fewer than ten
/// samples or an unusable start.
/// Most points the fit reads (see [`fit_damped_sine`]).
pub const MAX_FIT_POINTS: usize = 4000;

pub(crate) fn fit_damped_sine(
    t: &[f64],
    z: &[f64],
    origin: f64,
    (f_start, zeta_start): (f64, f64),
) -> Option<DampedSineFit> {
    if t.len() < 10 || !(f_start.is_finite() && f_start > 0.0) {
        return None;
    }
    // Long records are thinned to at most MAX_FIT_POINTS by an even stride: a few
    // thousand points pin five parameters, and each iteration costs one exp and one
    // sin_cos per point.
    let stride = t.len().div_ceil(MAX_FIT_POINTS).max(1);
    let z: Vec<f64> = z.iter().step_by(stride).copied().collect();
    let z = z.as_slice();
    let tau: Vec<f64> = t.iter().step_by(stride).map(|t| t - origin).collect();
    let mut p = linear_start(&tau, z, f_start, zeta_start.clamp(1e-4, 0.95))?;
    if !admissible(&p) {
        return None;
    }
    let (mut jtj, mut jtr, mut current) = normal_equations(&p, &tau, z);
    let mut damping = 1e-3;
    let mut iterations = 0;
    let termination = 'outer: loop {
        if iterations == MAX_ITERATIONS {
            break Termination::IterationLimit;
        }
        iterations += 1;
        loop {
            let mut a = jtj;
            for i in 0..5 {
                a[(i, i)] += damping * jtj[(i, i)].max(f64::MIN_POSITIVE);
            }
            let step = a.cholesky().map(|c| c.solve(&jtr));
            if let Some(step) = step {
                if damping <= 1e-3 && negligible(&step, &p) {
                    break 'outer Termination::SmallStep;
                }
                let trial = p + step;
                if admissible(&trial) {
                    let trial_ssr = ssr(&trial, &tau, z);
                    if trial_ssr < current {
                        let improvement = current - trial_ssr;
                        p = trial;
                        (jtj, jtr, current) = normal_equations(&p, &tau, z);
                        damping = (damping / 10.0).max(1e-12);
                        if improvement <= 1e-12 * (current + improvement) {
                            break 'outer Termination::SmallImprovement;
                        }
                        break;
                    }
                }
            }
            damping *= 10.0;
            if damping > MAX_DAMPING {
                break 'outer if at_noise_floor(&jtj, &jtr, current, tau.len()) {
                    Termination::NoiseFloor
                } else {
                    Termination::Stalled
                };
            }
        }
    };
    if p[2] < 0.0 {
        p[2] = -p[2];
        p[3] += PI;
    }
    p[3] = PI - (PI - p[3]).rem_euclid(TAU);
    let n = tau.len();
    let variance = current / (n - 5) as f64;
    let covariance = jtj.cholesky().map(|c| c.inverse() * variance);
    let se =
        |i: usize, scale: f64| covariance.and_then(|c| finite(c[(i, i)].max(0.0).sqrt() * scale));
    let (f, zeta) = (p[0], p[1]);
    Some(DampedSineFit {
        natural_frequency_hz: f,
        natural_frequency_se_hz: se(0, 1.0),
        damping_ratio: zeta,
        damping_ratio_se: se(1, 1.0),
        damped_frequency_hz: f * (1.0 - zeta * zeta).sqrt(),
        amplitude_m: p[2],
        amplitude_se_m: se(2, 1.0),
        phase_deg: p[3].to_degrees(),
        phase_se_deg: se(3, 180.0 / PI),
        offset_m: p[4],
        offset_se_m: se(4, 1.0),
        time_origin_s: origin,
        samples_used: n,
        residual_rms_m: (current / n as f64).sqrt(),
        iterations,
        converged: matches!(
            termination,
            Termination::SmallStep | Termination::SmallImprovement | Termination::NoiseFloor
        ),
        termination,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences() {
        let p = Params::new(1.7, 0.2, 0.18, 0.3, 0.37);
        for tau in [0.0, 0.37, 1.9] {
            let (_, g) = model(&p, tau);
            for i in 0..5 {
                let h = 1e-6 * p[i].abs().max(1e-3);
                let mut up = p;
                let mut down = p;
                up[i] += h;
                down[i] -= h;
                let numeric = (model(&up, tau).0 - model(&down, tau).0) / (2.0 * h);
                assert!(
                    (numeric - g[i]).abs() <= 1e-6 * (1.0 + g[i].abs()),
                    "{i} {tau}"
                );
            }
        }
    }

    #[test]
    fn noiseless_damped_sine_is_recovered_from_a_rough_start() {
        let truth = Params::new(2.47, 0.15, 0.18, -0.2, 0.37);
        let t: Vec<f64> = (0..300).map(|i| 0.5 + f64::from(i) / 60.0).collect();
        let z: Vec<f64> = t.iter().map(|&t| model(&truth, t - 0.5).0).collect();
        let fit = fit_damped_sine(&t, &z, 0.5, (2.3, 0.1)).unwrap();
        assert!(fit.converged, "{fit:?}");
        assert!((fit.natural_frequency_hz - 2.47).abs() < 1e-9);
        assert!((fit.damping_ratio - 0.15).abs() < 1e-9);
        assert!((fit.phase_deg - (-0.2f64).to_degrees()).abs() < 1e-6);
    }
}
