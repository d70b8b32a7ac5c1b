//! Parameter identification: which k_s, c_s and friction make the model match a track.
//!
//! The data are a tracked sprung-mass height `z_s(t_i)` [m] (and optionally the unsprung
//! one) at the track's own times `t_i` [s], absolute heights in the track's frame. The
//! model predicts
//!
//! ```text
//! ẑ_s(t_i) = offset + z_s,model(t_i − t0)        (z_s,model held at its start for t_i < t0)
//! ẑ_u(t_i) = offset_u + z_u,model(t_i − t0)
//! ```
//!
//! where `z_s,model` is the simulated response (exact linear engine, or the nonlinear one
//! when friction, lift-off or bump stops are on) from a release of `z0` above equilibrium
//! (default) or to a given road excitation from rest. The simulation runs on a 1 kHz grid
//! (or 4× the track's rate when that is higher) and is read at `t_i − t0` by cubic Hermite
//! interpolation on positions and velocities (error ~1e-9 m, far below video noise).
//!
//! Residuals are `ẑ − z` in metres. They are minimised by Levenberg–Marquardt (the
//! `levenberg-marquardt` crate, a MINPACK port) over transformed parameters: positive
//! physical parameters as `ln p`, parameters with `bounds` as `lo + (hi − lo)·σ(u)`, and
//! `offset`, `offset_u`, `t0`, `z0` unchanged; the Jacobian is a forward difference.
//! Uncertainties come from the Jacobian at the optimum in the physical parameters:
//! `cov = s²·(JᵀJ)⁻¹` with `s² = RSS/(m − n)`, standard error `√cov_ii`, correlation
//! `cov_ij/(σ_i·σ_j)`. They are `None` when `JᵀJ` is singular (a parameter the data do not
//! determine).
//!
//! Model choice compares the linear viscous model with viscous + Coulomb friction on the
//! same data by AIC = m·ln(RSS/m) + 2n and BIC = m·ln(RSS/m) + n·ln m (Gaussian errors);
//! friction "explains the track" when the friction model's BIC is lower by more than 10
//! (very strong evidence on the Kass–Raftery scale) and its f_c_s exceeds twice its
//! standard error.

use crate::model::STATES;
use crate::model::channels::SimulatedSeries;
use crate::model::excitation::{Excitation, Lift, Release};
use crate::model::nonlinear::{Terms, simulate_model};
use crate::model::params::{Params, STANDARD_GRAVITY};
use crate::model::spec::{SimSpec, sample_count};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use serde::{Deserialize, Serialize};
use std::cell::Cell;
use std::collections::BTreeMap;
use std::ops::ControlFlow;

/// A parameter the fit may adjust.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    utoipa::ToSchema,
)]
pub enum FitParam {
    #[serde(rename = "m_s")]
    MS,
    #[serde(rename = "m_u")]
    MU,
    #[serde(rename = "k_s")]
    KS,
    #[serde(rename = "c_s")]
    CS,
    #[serde(rename = "k_t")]
    KT,
    #[serde(rename = "c_t")]
    CT,
    #[serde(rename = "f_c_s")]
    FCS,
    #[serde(rename = "f_c_u")]
    FCU,
    /// Equilibrium height of the sprung marker in the track [m].
    #[serde(rename = "offset")]
    Offset,
    /// Equilibrium height of the unsprung marker [m] (fitted whenever z_u is).
    #[serde(rename = "offset_u")]
    OffsetU,
    /// Release time in the track's clock [s].
    #[serde(rename = "t0")]
    T0,
    /// Release displacement above equilibrium [m].
    #[serde(rename = "z0")]
    Z0,
}

impl FitParam {
    /// The wire name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::MS => "m_s",
            Self::MU => "m_u",
            Self::KS => "k_s",
            Self::CS => "c_s",
            Self::KT => "k_t",
            Self::CT => "c_t",
            Self::FCS => "f_c_s",
            Self::FCU => "f_c_u",
            Self::Offset => "offset",
            Self::OffsetU => "offset_u",
            Self::T0 => "t0",
            Self::Z0 => "z0",
        }
    }

    /// Whether the parameter is a physical one that must stay positive.
    #[must_use]
    pub fn is_positive(self) -> bool {
        !matches!(self, Self::Offset | Self::OffsetU | Self::T0 | Self::Z0)
    }

    fn is_friction(self) -> bool {
        matches!(self, Self::FCS | Self::FCU)
    }
}

/// A track: times [s] and heights [m], equally long, `t` strictly increasing.
#[derive(Debug, Clone, Copy)]
pub struct Track<'a> {
    pub t: &'a [f64],
    pub z_s: &'a [f64],
    pub z_u: Option<&'a [f64]>,
}

/// A validated fit: start values (also the fixed values), what is free, and the bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSpec {
    pub params: Params,
    pub terms: Terms,
    /// Road excitation; `None` is a release of `z0` from rest.
    pub excitation: Option<Excitation>,
    /// How the bench was lifted for a release.
    pub lift: Lift,
    pub offset_m: f64,
    pub offset_u_m: f64,
    pub t0_s: f64,
    pub z0_m: f64,
    /// Free parameters, in output order, without repeats.
    pub free: Vec<FitParam>,
    /// Optional `(lo, hi)` per free parameter, `lo < hi`, containing the start value.
    pub bounds: BTreeMap<FitParam, (f64, f64)>,
}

/// One fitted value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Estimate {
    pub value: f64,
    /// One standard error; `None` when the data do not determine the parameter.
    pub std_error: Option<f64>,
}

/// What a fit found.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct FitOutcome {
    /// Free parameters in order, with their estimates.
    pub names: Vec<&'static str>,
    pub estimates: BTreeMap<&'static str, Estimate>,
    /// Correlation matrix of the estimates, rows and columns in `names` order.
    pub correlation: Vec<Vec<Option<f64>>>,
    /// RMS residual at the start values [m].
    pub rms_before_m: f64,
    /// RMS residual at the optimum [m].
    pub rms_after_m: f64,
    /// Residual sum of squares at the optimum [m²].
    pub rss_m2: f64,
    /// Number of residuals.
    pub residuals: usize,
    /// Levenberg–Marquardt iterations (Jacobian evaluations).
    pub iterations: usize,
    /// Model evaluations in all.
    pub evaluations: usize,
    /// Why the solver stopped, in words.
    pub stop_reason: String,
    pub converged: bool,
    /// Every value of the fitted model (free and fixed).
    #[schema(value_type = Object)]
    pub fitted: FittedModel,
}

/// The complete fitted model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FittedModel {
    pub params: Params,
    pub terms: Terms,
    pub offset_m: f64,
    pub offset_u_m: f64,
    pub t0_s: f64,
    pub z0_m: f64,
}

impl FittedModel {
    /// The field that parameter `p` sets.
    pub fn slot(&mut self, p: FitParam) -> &mut f64 {
        match p {
            FitParam::MS => &mut self.params.m_s,
            FitParam::MU => &mut self.params.m_u,
            FitParam::KS => &mut self.params.k_s,
            FitParam::CS => &mut self.params.c_s,
            FitParam::KT => &mut self.params.k_t,
            FitParam::CT => &mut self.params.c_t,
            FitParam::FCS => &mut self.terms.f_c_s,
            FitParam::FCU => &mut self.terms.f_c_u,
            FitParam::Offset => &mut self.offset_m,
            FitParam::OffsetU => &mut self.offset_u_m,
            FitParam::T0 => &mut self.t0_s,
            FitParam::Z0 => &mut self.z0_m,
        }
    }
}

impl FitSpec {
    /// The start values, as a model.
    #[must_use]
    pub fn start(&self) -> FittedModel {
        FittedModel {
            params: self.params,
            terms: self.terms,
            offset_m: self.offset_m,
            offset_u_m: self.offset_u_m,
            t0_s: self.t0_s,
            z0_m: self.z0_m,
        }
    }

    /// Takes the start values from a model.
    pub fn set_start(&mut self, m: &FittedModel) {
        self.params = m.params;
        self.terms = m.terms;
        self.offset_m = m.offset_m;
        self.offset_u_m = m.offset_u_m;
        self.t0_s = m.t0_s;
        self.z0_m = m.z0_m;
    }

    /// Moves start values outside their bounds just inside them (by 1e-6 of the range),
    /// except for the parameters in `keep`.
    pub fn clamp_starts_into_bounds(&mut self, keep: &[FitParam]) {
        let mut m = self.start();
        for (p, (lo, hi)) in &self.bounds {
            if keep.contains(p) {
                continue;
            }
            let margin = 1e-6 * (hi - lo);
            let v = m.slot(*p);
            *v = v.clamp(lo + margin, hi - margin);
        }
        self.set_start(&m);
    }
}

/// Why a fit could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("fit cancelled")]
    Cancelled,
    #[error("the model cannot be evaluated at the start values: {0}")]
    BadStart(String),
}

/// Forward-difference step of the Jacobian, relative to the solver's variable (at least 1
/// in size). The model is an adaptive integration with a local tolerance of 1e-8, whose
/// output wobbles at about that level as parameters move; a difference step must move
/// the output well above it. With 1e-6 the Jacobian was mostly that wobble for weakly
/// identified parameters (a small friction force), and the solver stalled.
const JACOBIAN_STEP: f64 = 1e-4;

/// How one parameter is mapped to the unconstrained variable the solver moves.
#[derive(Debug, Clone, Copy)]
enum Transform {
    Identity,
    Log,
    Logistic(f64, f64),
}

impl Transform {
    fn to_value(self, u: f64) -> f64 {
        match self {
            Self::Identity => u,
            Self::Log => u.exp(),
            Self::Logistic(lo, hi) => lo + (hi - lo) / (1.0 + (-u).exp()),
        }
    }

    fn to_unconstrained(self, p: f64) -> f64 {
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
    fn slope(self, p: f64) -> f64 {
        match self {
            Self::Identity => 1.0,
            Self::Log => p,
            Self::Logistic(lo, hi) => (p - lo) * (hi - p) / (hi - lo),
        }
    }
}

/// Residual sum of squares and the fitted model of a parameter vector.
struct Model<'a> {
    track: Track<'a>,
    spec: &'a FitSpec,
    transforms: Vec<Transform>,
    rate_hz: f64,
}

impl Model<'_> {
    fn apply(&self, theta: &[f64]) -> FittedModel {
        let mut m = self.spec.start();
        for (p, v) in self.spec.free.iter().zip(theta) {
            *m.slot(*p) = *v;
        }
        m
    }

    /// Residuals `ẑ − z` [m] of the model `m`, or `None` when it cannot be simulated.
    fn residuals(&self, m: &FittedModel) -> Option<Vec<f64>> {
        let series = simulate_fitted(self.spec, m, self.track.t, self.rate_hz)?;
        let read = |states: (&[f64], &[f64]), tau: f64| hermite(states, self.rate_hz, tau);
        let mut out = Vec::with_capacity(self.track.t.len() * 2);
        for (t, z) in self.track.t.iter().zip(self.track.z_s) {
            out.push(m.offset_m + read((&series.z_s, &series.v_s), t - m.t0_s) - z);
        }
        if let Some(z_u) = self.track.z_u {
            for (t, z) in self.track.t.iter().zip(z_u) {
                out.push(m.offset_u_m + read((&series.z_u, &series.v_u), t - m.t0_s) - z);
            }
        }
        out.iter().all(|r| r.is_finite()).then_some(out)
    }
}

/// Simulates a fitted model from its release (or its excitation) up to the end of `t`.
fn simulate_fitted(
    spec: &FitSpec,
    m: &FittedModel,
    t: &[f64],
    rate_hz: f64,
) -> Option<SimulatedSeries> {
    let last = *t.last()?;
    let duration_s = (last - m.t0_s).max(1.0 / rate_hz);
    let n_samples = sample_count(duration_s, rate_hz)? + 1;
    let (excitation, initial) = match &spec.excitation {
        Some(e) => (e.clone(), [0.0; STATES]),
        None => {
            let e = Excitation::Release(Release {
                from_height_m: None,
                rest_height_m: None,
                displacement_m: Some(m.z0_m),
                lift: spec.lift,
            });
            let q0 = e.initial_state(&m.params)?;
            (e, q0)
        }
    };
    let sim = SimSpec {
        params: m.params,
        excitation,
        initial,
        duration_s,
        sample_rate_hz: rate_hz,
        n_samples,
    };
    simulate_model(&sim, &m.terms, &mut |_| ControlFlow::Continue(())).ok()
}

/// Cubic Hermite interpolation of a sampled position with its velocity at time `tau` [s]
/// (held at the first sample before 0 and at the last after the end).
fn hermite((z, v): (&[f64], &[f64]), rate_hz: f64, tau: f64) -> f64 {
    let x = tau * rate_hz;
    if x <= 0.0 {
        return z[0];
    }
    let k = x.floor() as usize;
    if k + 1 >= z.len() {
        return z[z.len() - 1];
    }
    let s = x - k as f64;
    let h = 1.0 / rate_hz;
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * z[k]
        + (s3 - 2.0 * s2 + s) * h * v[k]
        + (-2.0 * s3 + 3.0 * s2) * z[k + 1]
        + (s3 - s2) * h * v[k + 1]
}

/// The solver's view of the problem: the unconstrained variables and the model.
struct Problem<'a, 'c> {
    model: &'a Model<'a>,
    u: DVector<f64>,
    evaluations: Cell<usize>,
    jacobians: Cell<usize>,
    stopped: Cell<bool>,
    control: &'c dyn Fn(usize) -> ControlFlow<()>,
}

impl Problem<'_, '_> {
    fn theta(&self, u: &DVector<f64>) -> Vec<f64> {
        u.iter()
            .zip(&self.model.transforms)
            .map(|(u, t)| t.to_value(*u))
            .collect()
    }

    fn eval(&self, u: &DVector<f64>) -> Option<Vec<f64>> {
        if self.stopped.get() {
            return None;
        }
        let n = self.evaluations.get() + 1;
        self.evaluations.set(n);
        if (self.control)(n).is_break() {
            self.stopped.set(true);
            return None;
        }
        self.model.residuals(&self.model.apply(&self.theta(u)))
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.eval(&self.u).map(DVector::from_vec)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.jacobians.set(self.jacobians.get() + 1);
        let base = self.eval(&self.u)?;
        let mut j = DMatrix::zeros(base.len(), self.u.len());
        for c in 0..self.u.len() {
            let step = JACOBIAN_STEP * self.u[c].abs().max(1.0);
            let mut u = self.u.clone();
            u[c] += step;
            let r = self.eval(&u)?;
            for (row, (a, b)) in r.iter().zip(&base).enumerate() {
                j[(row, c)] = (a - b) / step;
            }
        }
        Some(j)
    }
}

fn describe(reason: &TerminationReason) -> (String, bool) {
    let text = match reason {
        TerminationReason::Converged { ftol, xtol } => match (ftol, xtol) {
            (true, true) => "converged: residuals and parameters stopped changing".to_string(),
            (true, false) => "converged: the residual sum of squares stopped falling".to_string(),
            _ => "converged: the parameters stopped changing".to_string(),
        },
        TerminationReason::Orthogonal => {
            "converged: the residuals are orthogonal to the Jacobian".to_string()
        }
        TerminationReason::ResidualsZero => "converged: the residuals are zero".to_string(),
        TerminationReason::LostPatience => {
            "stopped: the evaluation budget ran out before convergence".to_string()
        }
        TerminationReason::NoImprovementPossible(what) => {
            format!("stopped: no further improvement possible ({what})")
        }
        TerminationReason::User(_) => {
            "stopped: the model could not be evaluated at a trial point".to_string()
        }
        other => format!("stopped: {other:?}"),
    };
    (text, reason.was_successful())
}

/// Sample rate of the simulation behind a fit: 1 kHz, or 4× the track's rate [Hz].
fn simulation_rate_hz(t: &[f64]) -> f64 {
    let span = t[t.len() - 1] - t[0];
    let track_rate = (t.len() - 1) as f64 / span;
    (4.0 * track_rate).max(1000.0)
}

/// Fits `spec.free` to `track`. `control` is called with the number of model evaluations
/// so far and may stop the fit.
///
/// # Errors
/// [`FitError::Cancelled`] when `control` breaks; [`FitError::BadStart`] when the model
/// cannot be evaluated at the start values.
///
/// # Panics
/// When `track` has fewer than two samples or more free parameters than residuals
/// (callers validate both).
pub fn fit(
    track: Track<'_>,
    spec: &FitSpec,
    control: &dyn Fn(usize) -> ControlFlow<()>,
) -> Result<FitOutcome, FitError> {
    assert!(track.t.len() >= 2, "a track needs two samples");
    let transforms: Vec<Transform> = spec
        .free
        .iter()
        .map(|p| match spec.bounds.get(p) {
            Some(&(lo, hi)) => Transform::Logistic(lo, hi),
            None if p.is_positive() => Transform::Log,
            None => Transform::Identity,
        })
        .collect();
    let model = Model {
        track,
        spec,
        transforms,
        rate_hz: simulation_rate_hz(track.t),
    };
    let start = model.apply(&[]);
    let start_theta: Vec<f64> = spec.free.iter().map(|p| value_of(&start, *p)).collect();
    let before = model
        .residuals(&start)
        .ok_or_else(|| FitError::BadStart("the simulation failed".into()))?;
    let m = before.len();
    assert!(m > spec.free.len(), "more free parameters than residuals");
    let u0 = DVector::from_iterator(
        spec.free.len(),
        start_theta
            .iter()
            .zip(&model.transforms)
            .map(|(p, t)| t.to_unconstrained(*p)),
    );
    let problem = Problem {
        model: &model,
        u: u0,
        evaluations: Cell::new(0),
        jacobians: Cell::new(0),
        stopped: Cell::new(false),
        control,
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(30)
        .minimize(problem);
    if problem.stopped.get() {
        return Err(FitError::Cancelled);
    }
    let theta = problem.theta(&problem.u);
    let fitted = model.apply(&theta);
    // A failed last trial point is reported, but the best point is the one the solver holds.
    let after = model
        .residuals(&fitted)
        .ok_or_else(|| FitError::BadStart("the fitted model cannot be simulated".into()))?;
    let rss: f64 = after.iter().map(|r| r * r).sum();
    let (stop_reason, converged) = describe(&report.termination);
    let (std_errors, correlation) = uncertainties(&problem, &theta, rss);
    let names: Vec<&'static str> = spec.free.iter().map(|p| p.name()).collect();
    let estimates = names
        .iter()
        .zip(theta.iter().zip(&std_errors))
        .map(|(n, (v, se))| {
            (
                *n,
                Estimate {
                    value: *v,
                    std_error: *se,
                },
            )
        })
        .collect();
    Ok(FitOutcome {
        names,
        estimates,
        correlation,
        rms_before_m: rms(&before),
        rms_after_m: (rss / m as f64).sqrt(),
        rss_m2: rss,
        residuals: m,
        iterations: problem.jacobians.get(),
        evaluations: problem.evaluations.get(),
        stop_reason,
        converged,
        fitted,
    })
}

fn rms(r: &[f64]) -> f64 {
    (r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64).sqrt()
}

fn value_of(m: &FittedModel, p: FitParam) -> f64 {
    let mut m = *m;
    *m.slot(p)
}

type Uncertainties = (Vec<Option<f64>>, Vec<Vec<Option<f64>>>);

/// Standard errors and correlations from the Jacobian at the optimum, in physical units.
fn uncertainties(problem: &Problem<'_, '_>, theta: &[f64], rss: f64) -> Uncertainties {
    let n = theta.len();
    let none = || (vec![None; n], vec![vec![None; n]; n]);
    let Some(mut j) = problem.jacobian() else {
        return none();
    };
    let m = j.nrows();
    for (c, (t, p)) in problem.model.transforms.iter().zip(theta).enumerate() {
        let slope = t.slope(*p);
        if slope == 0.0 || !slope.is_finite() {
            return none();
        }
        j.column_mut(c).unscale_mut(slope);
    }
    let jtj = j.transpose() * &j;
    let Some(inv) = jtj.try_inverse() else {
        return none();
    };
    let s2 = rss / (m - n) as f64;
    let cov = inv * s2;
    let se: Vec<Option<f64>> = (0..n)
        .map(|i| {
            let v = cov[(i, i)];
            (v.is_finite() && v >= 0.0).then(|| v.sqrt())
        })
        .collect();
    let corr = (0..n)
        .map(|i| {
            (0..n)
                .map(|k| match (se[i], se[k]) {
                    (Some(a), Some(_)) if i == k && a > 0.0 => Some(1.0),
                    (Some(a), Some(b)) if a > 0.0 && b > 0.0 => {
                        let r = cov[(i, k)] / (a * b);
                        r.is_finite().then_some(r.clamp(-1.0, 1.0))
                    }
                    _ => None,
                })
                .collect()
        })
        .collect();
    (se, corr)
}

/// One row of the model-choice table.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Candidate {
    /// `viscous` or `viscous_coulomb`.
    pub model: &'static str,
    pub free: Vec<&'static str>,
    pub rms_m: f64,
    pub rss_m2: f64,
    pub aic: f64,
    pub bic: f64,
    #[schema(value_type = Object)]
    pub estimates: BTreeMap<&'static str, Estimate>,
    pub converged: bool,
}

/// Linear viscous against viscous + Coulomb friction on the same data.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct ModelChoice {
    pub candidates: Vec<Candidate>,
    /// BIC(viscous) − BIC(viscous + Coulomb): positive favours friction.
    pub delta_bic: f64,
    pub friction_explains_track: bool,
    pub verdict: String,
}

/// AIC and BIC of a least-squares fit with `k` parameters on `m` residuals.
#[must_use]
pub fn information_criteria(rss: f64, m: usize, k: usize) -> (f64, f64) {
    let m_f = m as f64;
    let base = m_f * (rss.max(f64::MIN_POSITIVE) / m_f).ln();
    (base + 2.0 * k as f64, base + k as f64 * m_f.ln())
}

fn candidate(model: &'static str, outcome: &FitOutcome) -> Candidate {
    let (aic, bic) = information_criteria(outcome.rss_m2, outcome.residuals, outcome.names.len());
    Candidate {
        model,
        free: outcome.names.clone(),
        rms_m: outcome.rms_after_m,
        rss_m2: outcome.rss_m2,
        aic,
        bic,
        estimates: outcome.estimates.clone(),
        converged: outcome.converged,
    }
}

/// The two fits of the model choice, derived from `spec`: friction off and not free, then
/// `f_c_s` free (started at 2 % of the body weight when it was off).
#[must_use]
pub fn model_choice_specs(spec: &FitSpec) -> (FitSpec, FitSpec) {
    let mut viscous = spec.clone();
    viscous.free.retain(|p| !p.is_friction());
    viscous.terms.f_c_s = 0.0;
    viscous.terms.f_c_u = 0.0;
    let mut coulomb = viscous.clone();
    coulomb.free.push(FitParam::FCS);
    coulomb.terms.f_c_s = if spec.terms.f_c_s > 0.0 {
        spec.terms.f_c_s
    } else {
        0.02 * spec.params.m_s * STANDARD_GRAVITY
    };
    if let Some(&(lo, hi)) = coulomb.bounds.get(&FitParam::FCS) {
        coulomb.terms.f_c_s = coulomb.terms.f_c_s.clamp(lo, hi);
    }
    (viscous, coulomb)
}

/// `spec` started at the values of `m` for every non-friction parameter (friction keeps
/// its own start, inside its bounds).
#[must_use]
pub fn started_from(spec: &FitSpec, m: &FittedModel) -> FitSpec {
    let mut out = spec.clone();
    out.set_start(&FittedModel {
        terms: spec.terms,
        ..*m
    });
    out.clamp_starts_into_bounds(&[FitParam::FCS, FitParam::FCU]);
    out
}

/// Fits `spec` in two stages when friction is free: first without friction, then with it
/// from that optimum, from several friction starts (the given one and 0.1, 1, 3 and 10 %
/// of the body weight), keeping the lowest residual. The final rest position of a body
/// with Coulomb friction depends steeply on the parameters (the number of half-cycles
/// before it sticks), so the residual has several minima; a handful of starts from the
/// viscous optimum finds the right one where a single start often does not. The 0.1 %
/// start begins close to the viscous optimum's residual, so on a track without friction
/// the friction model does not end worse than the viscous model it contains. A start
/// whose fit cannot be simulated is dropped.
///
/// # Errors
/// As [`fit`].
pub fn fit_staged(
    track: Track<'_>,
    spec: &FitSpec,
    control: &dyn Fn(usize) -> ControlFlow<()>,
) -> Result<FitOutcome, FitError> {
    if !spec.free.iter().any(|p| p.is_friction()) {
        return fit(track, spec, control);
    }
    let (viscous, _) = model_choice_specs(spec);
    let first = fit(track, &viscous, control)?;
    fit_from_viscous(track, spec, &first, control)
}

/// The second stage of [`fit_staged`], from the viscous fit `first`.
fn fit_from_viscous(
    track: Track<'_>,
    spec: &FitSpec,
    first: &FitOutcome,
    control: &dyn Fn(usize) -> ControlFlow<()>,
) -> Result<FitOutcome, FitError> {
    let from = started_from(spec, &first.fitted);
    let weight = spec.params.m_s * STANDARD_GRAVITY;
    let mut best: Option<FitOutcome> = None;
    let mut failure = None;
    let (mut iterations, mut evaluations) = (first.iterations, first.evaluations);
    for share in [0.0, 1e-3, 0.01, 0.03, 0.1] {
        let mut start = from.clone();
        for p in &spec.free {
            let value = if share == 0.0 {
                friction_start(spec, *p)
            } else {
                share * weight
            };
            match p {
                FitParam::FCS => start.terms.f_c_s = value,
                FitParam::FCU => start.terms.f_c_u = value,
                _ => {}
            }
        }
        // A start that leads nowhere simulable is dropped; the others may still succeed.
        let out = match fit(track, &clamp_friction(start), control) {
            Ok(out) => out,
            Err(FitError::Cancelled) => return Err(FitError::Cancelled),
            Err(e) => {
                failure = Some(e);
                continue;
            }
        };
        iterations += out.iterations;
        evaluations += out.evaluations;
        if best.as_ref().is_none_or(|b| out.rss_m2 < b.rss_m2) {
            best = Some(out);
        }
    }
    let Some(mut out) = best else {
        return Err(failure.unwrap_or(FitError::Cancelled));
    };
    if let Some(before) = rms_at_start(track, spec) {
        out.rms_before_m = before;
    }
    out.iterations = iterations;
    out.evaluations = evaluations;
    Ok(out)
}

/// RMS residual of `spec` at its start values [m].
fn rms_at_start(track: Track<'_>, spec: &FitSpec) -> Option<f64> {
    let model = Model {
        track,
        spec,
        transforms: Vec::new(),
        rate_hz: simulation_rate_hz(track.t),
    };
    model.residuals(&model.apply(&[])).map(|r| rms(&r))
}

/// The start of a friction parameter: its given value, or 2 % of the body weight when off.
fn friction_start(spec: &FitSpec, p: FitParam) -> f64 {
    let given = match p {
        FitParam::FCU => spec.terms.f_c_u,
        _ => spec.terms.f_c_s,
    };
    if given > 0.0 {
        given
    } else {
        0.02 * spec.params.m_s * STANDARD_GRAVITY
    }
}

/// Friction starts moved inside their bounds.
fn clamp_friction(mut spec: FitSpec) -> FitSpec {
    for (p, (lo, hi)) in &spec.bounds {
        let inside = |v: f64| v.clamp(lo + 1e-6 * (hi - lo), hi - 1e-6 * (hi - lo));
        match p {
            FitParam::FCS => spec.terms.f_c_s = inside(spec.terms.f_c_s),
            FitParam::FCU => spec.terms.f_c_u = inside(spec.terms.f_c_u),
            _ => {}
        }
    }
    spec
}

/// The two fits of the model choice: viscous, and viscous + Coulomb staged from it.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub viscous: FitOutcome,
    pub coulomb: FitOutcome,
    pub choice: ModelChoice,
}

/// Runs the two fits of the model choice (the friction one staged from the viscous
/// optimum) and builds the table.
///
/// # Errors
/// As [`fit`].
pub fn compare_models(
    track: Track<'_>,
    spec: &FitSpec,
    control: &dyn Fn(usize) -> ControlFlow<()>,
) -> Result<Comparison, FitError> {
    let (viscous_spec, coulomb_spec) = model_choice_specs(spec);
    let viscous = fit(track, &viscous_spec, control)?;
    let coulomb = fit_from_viscous(track, &coulomb_spec, &viscous, control)?;
    let choice = model_choice(&viscous, &coulomb);
    Ok(Comparison {
        viscous,
        coulomb,
        choice,
    })
}

/// The requested fit, reusing a model-choice fit when it is the same fit.
///
/// # Errors
/// As [`fit`].
pub fn fit_or_reuse(
    track: Track<'_>,
    spec: &FitSpec,
    comparison: Option<&Comparison>,
    control: &dyn Fn(usize) -> ControlFlow<()>,
) -> Result<FitOutcome, FitError> {
    if let Some(c) = comparison {
        let (viscous, coulomb) = model_choice_specs(spec);
        if *spec == viscous {
            return Ok(c.viscous.clone());
        }
        let sorted = |v: &[FitParam]| {
            let mut v = v.to_vec();
            v.sort_unstable();
            v
        };
        if sorted(&spec.free) == sorted(&coulomb.free)
            && spec.terms.f_c_u == 0.0
            && spec.bounds == coulomb.bounds
        {
            // Same fit as the friction candidate (its parameters in the candidate's order) up
            // to the friction start, which the staged fit tries several of anyway.
            return Ok(c.coulomb.clone());
        }
    }
    fit_staged(track, spec, control)
}

/// Builds the model-choice table from the two fits of [`model_choice_specs`].
#[must_use]
pub fn model_choice(viscous: &FitOutcome, coulomb: &FitOutcome) -> ModelChoice {
    let a = candidate("viscous", viscous);
    let b = candidate("viscous_coulomb", coulomb);
    let delta_bic = a.bic - b.bic;
    let friction = coulomb.estimates.get("f_c_s");
    let significant = friction.is_some_and(|e| e.std_error.is_some_and(|se| e.value > 2.0 * se));
    let explains = delta_bic > 10.0 && significant;
    let f_text = friction.map_or_else(String::new, |e| match e.std_error {
        Some(se) => format!("f_c_s = {:.3} ± {:.3} N", e.value, se),
        None => format!("f_c_s = {:.3} N (undetermined)", e.value),
    });
    let verdict = if explains {
        format!(
            "Friction explains the track: adding Coulomb friction ({f_text}) lowers the RMS residual from {:.2} mm to {:.2} mm and the BIC by {delta_bic:.1} (> 10, very strong evidence).",
            a.rms_m * 1e3,
            b.rms_m * 1e3
        )
    } else if delta_bic > 10.0 {
        format!(
            "The friction model fits better (BIC lower by {delta_bic:.1}) but its friction is not significant ({f_text}); treat the verdict as open."
        )
    } else {
        format!(
            "Friction is not needed: the viscous model explains the track as well (BIC difference {delta_bic:.1} ≤ 10; {f_text})."
        )
    };
    ModelChoice {
        candidates: vec![a, b],
        delta_bic,
        friction_explains_track: explains,
        verdict,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};

    /// A synthetic track of the model `truth` at 60 fps for 5 s, with Gaussian noise of
    /// `noise_m` (Box–Muller on a seeded ChaCha stream), offset 0.37 m, released at 0.2 s.
    fn synthetic(params: Params, terms: Terms, noise_m: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let spec = FitSpec {
            params,
            terms,
            excitation: None,
            lift: Lift::Bench,
            offset_m: 0.37,
            offset_u_m: 0.0,
            t0_s: 0.2,
            z0_m: 0.05,
            free: Vec::new(),
            bounds: BTreeMap::new(),
        };
        let t: Vec<f64> = (0..=300).map(|k| f64::from(k) / 60.0).collect();
        let m = Model {
            track: Track {
                t: &t,
                z_s: &vec![0.0; t.len()],
                z_u: None,
            },
            spec: &spec,
            transforms: Vec::new(),
            rate_hz: simulation_rate_hz(&t),
        };
        let clean = m.residuals(&m.apply(&[])).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let z = clean
            .iter()
            .map(|c| {
                let (a, b) = (uniform().max(1e-300), uniform());
                c + noise_m * (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
            })
            .collect();
        (t, z)
    }

    fn start(free: &[FitParam], terms: Terms) -> FitSpec {
        FitSpec {
            params: Params {
                k_s: 150.0,
                c_s: 5.0,
                ..Params::TABLE1
            },
            terms,
            excitation: None,
            lift: Lift::Bench,
            offset_m: 0.36,
            offset_u_m: 0.0,
            t0_s: 0.15,
            z0_m: 0.04,
            free: free.to_vec(),
            bounds: BTreeMap::new(),
        }
    }

    fn go(_: usize) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }

    use FitParam::{CS, KS, Offset, T0, Z0};

    #[test]
    fn recovers_k_s_and_c_s_within_2_percent_from_a_noisy_60_fps_track() {
        let (t, z) = synthetic(Params::TABLE1, Terms::NONE, 0.7e-3, 1);
        let track = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let out = fit(track, &start(&[KS, CS, Offset, T0, Z0], Terms::NONE), &go).unwrap();
        let k = out.estimates["k_s"];
        let c = out.estimates["c_s"];
        assert!((k.value / 200.0 - 1.0).abs() < 0.02, "{k:?}");
        assert!((c.value / 8.0 - 1.0).abs() < 0.02, "{c:?}");
        assert!(out.converged, "{}", out.stop_reason);
        // The residual is the noise: 0.7 mm within 10 %.
        assert!(
            (out.rms_after_m / 0.7e-3 - 1.0).abs() < 0.1,
            "{}",
            out.rms_after_m
        );
        assert!(out.rms_before_m > 5.0 * out.rms_after_m);
        // The true values lie within 3 standard errors.
        assert!((k.value - 200.0).abs() < 3.0 * k.std_error.unwrap());
        let n = out.names.len();
        assert!((0..n).all(|i| out.correlation[i][i] == Some(1.0)));
    }

    #[test]
    fn recovers_friction_within_10_percent_and_the_model_choice_finds_it() {
        let truth = Terms {
            f_c_s: 0.4,
            ..Terms::NONE
        };
        let (t, z) = synthetic(Params::TABLE1, truth, 0.7e-3, 2);
        let track = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let spec = start(&[KS, CS, FitParam::FCS, Offset, T0, Z0], Terms::NONE);
        let comparison = compare_models(track, &spec, &go).unwrap();
        let with_friction = fit_or_reuse(track, &spec, Some(&comparison), &go).unwrap();
        assert_eq!(with_friction, comparison.coulomb);
        let f = with_friction.estimates["f_c_s"];
        assert!((f.value / 0.4 - 1.0).abs() < 0.1, "{f:?}");
        assert!((with_friction.estimates["k_s"].value / 200.0 - 1.0).abs() < 0.02);
        assert!((with_friction.estimates["c_s"].value / 8.0 - 1.0).abs() < 0.02);
        let choice = comparison.choice;
        assert!(choice.friction_explains_track, "{}", choice.verdict);
        // The friction model contains the viscous one: it never fits worse.
        assert!(choice.candidates[1].rss_m2 <= choice.candidates[0].rss_m2);
    }

    #[test]
    fn a_viscous_track_gets_the_verdict_that_friction_is_not_needed() {
        let (t, z) = synthetic(Params::TABLE1, Terms::NONE, 0.7e-3, 3);
        let track = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let (viscous, coulomb) = model_choice_specs(&start(&[KS, CS, Offset, T0, Z0], Terms::NONE));
        let choice = model_choice(
            &fit(track, &viscous, &go).unwrap(),
            &fit(track, &coulomb, &go).unwrap(),
        );
        assert!(!choice.friction_explains_track, "{}", choice.verdict);
    }

    #[test]
    fn bounds_keep_a_parameter_inside_them() {
        let (t, z) = synthetic(Params::TABLE1, Terms::NONE, 0.7e-3, 4);
        let track = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let mut spec = start(&[KS, CS, Offset, T0, Z0], Terms::NONE);
        spec.bounds.insert(KS, (100.0, 180.0));
        let out = fit(track, &spec, &go).unwrap();
        let k = out.estimates["k_s"].value;
        assert!((100.0..=180.0).contains(&k) && k > 175.0, "{k}");
    }

    #[test]
    fn a_stop_request_cancels_the_fit() {
        let (t, z) = synthetic(Params::TABLE1, Terms::NONE, 0.7e-3, 5);
        let track = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let stop = |n: usize| {
            if n > 3 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let r = fit(track, &start(&[KS, CS], Terms::NONE), &stop);
        assert_eq!(r.unwrap_err(), FitError::Cancelled);
    }

    #[test]
    fn information_criteria_penalise_parameters() {
        let (aic1, bic1) = information_criteria(1.0, 100, 2);
        let (aic2, bic2) = information_criteria(1.0, 100, 3);
        assert!((aic2 - aic1 - 2.0).abs() < 1e-12);
        assert!((bic2 - bic1 - 100f64.ln()).abs() < 1e-12);
    }
}
