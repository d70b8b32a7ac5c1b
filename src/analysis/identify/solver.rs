//! The Levenberg–Marquardt adapter: the fit as a [`LeastSquaresProblem`] of the
//! `levenberg-marquardt` crate (a MINPACK port), and [`fit`], which runs it.
//!
//! The solver moves the unconstrained variables of [`super::transform`]; residuals are in
//! metres. The Jacobian is a forward difference of step [`JACOBIAN_STEP`] relative to each
//! variable. `control` is asked before every model evaluation and may stop the fit, which
//! then ends as [`FitError::Cancelled`].

use super::parameter::value_of;
use super::residuals::{Model, rms, simulation_rate_hz};
use super::spec::{Estimate, FitError, FitOutcome, FitSpec, Track};
use super::transform::Transform;
use super::uncertainty::uncertainties;
use crate::model::budget::{Exceeded, Meter};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use std::cell::Cell;
use std::ops::ControlFlow;

/// Forward-difference step of the Jacobian, relative to the solver's variable (at least 1
/// in size). The model is an adaptive integration with a local tolerance of 1e-8, whose
/// output wobbles at about that level as parameters move; a difference step must move
/// the output well above it. With 1e-6 the Jacobian was mostly that wobble for weakly
/// identified parameters (a small friction force), and the solver stalled.
const JACOBIAN_STEP: f64 = 1e-4;

/// The solver's view of the problem: the unconstrained variables and the model.
pub(super) struct Problem<'a, 'c> {
    pub(super) model: &'a Model<'a>,
    u: DVector<f64>,
    evaluations: Cell<usize>,
    jacobians: Cell<usize>,
    stopped: Cell<bool>,
    /// The budget that ran out, when one did (the fit then stops).
    exceeded: Cell<Option<Exceeded>>,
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
        let residuals = self
            .model
            .meter
            .charge_evaluation()
            .and_then(|()| self.model.residuals(&self.model.apply(&self.theta(u))));
        residuals.unwrap_or_else(|e| {
            self.exceeded.set(Some(e));
            self.stopped.set(true);
            None
        })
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

/// Fits `spec.free` to `track`. `control` is called with the number of model evaluations
/// so far and may stop the fit.
///
/// # Errors
/// [`FitError::Cancelled`] when `control` breaks; [`FitError::BadStart`] when the model
/// cannot be simulated at the start values, [`FitError::Unsimulable`] at the values the
/// solver ended at; [`FitError::OverBudget`] when the fit needs
/// more evaluations, steps or memory than `meter` allows.
///
/// # Panics
/// When `track` has fewer than two samples or more free parameters than residuals
/// (callers validate both).
pub fn fit(
    track: Track<'_>,
    spec: &FitSpec,
    meter: &Meter,
    control: &dyn Fn(usize) -> ControlFlow<()>,
) -> Result<FitOutcome, FitError> {
    assert!(track.t.len() >= 2, "a track needs two samples");
    let transforms = Transform::of_free(spec);
    let model = Model {
        track,
        spec,
        transforms,
        rate_hz: simulation_rate_hz(track.t),
        meter,
    };
    let start = model.apply(&[]);
    let start_theta: Vec<f64> = spec.free.iter().map(|p| value_of(&start, *p)).collect();
    let before = model.residuals(&start)?.ok_or(FitError::BadStart)?;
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
        exceeded: Cell::new(None),
        control,
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(30)
        .minimize(problem);
    if let Some(e) = problem.exceeded.get() {
        return Err(FitError::OverBudget(e));
    }
    if problem.stopped.get() {
        return Err(FitError::Cancelled);
    }
    let theta = problem.theta(&problem.u);
    let fitted = model.apply(&theta);
    // A failed last trial point is reported, but the best point is the one the solver holds.
    let after = model.residuals(&fitted)?.ok_or(FitError::Unsimulable)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::identify::parameter::FitParam;
    use crate::analysis::identify::test_support::{go, start, synthetic};
    use crate::model::params::Params;
    use crate::model::terms::Terms;

    use FitParam::{CS, KS, Offset, T0, Z0};

    #[test]
    fn recovers_k_s_and_c_s_within_2_percent_from_a_noisy_60_fps_track() {
        let (t, z) = synthetic(Params::TABLE1, Terms::NONE, 0.7e-3, 1);
        let track = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let out = fit(
            track,
            &start(&[KS, CS, Offset, T0, Z0], Terms::NONE),
            &Meter::unlimited(),
            &go,
        )
        .unwrap();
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
    fn bounds_keep_a_parameter_inside_them() {
        let (t, z) = synthetic(Params::TABLE1, Terms::NONE, 0.7e-3, 4);
        let track = Track {
            t: &t,
            z_s: &z,
            z_u: None,
        };
        let mut spec = start(&[KS, CS, Offset, T0, Z0], Terms::NONE);
        spec.bounds.insert(KS, (100.0, 180.0));
        let out = fit(track, &spec, &Meter::unlimited(), &go).unwrap();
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
        let r = fit(
            track,
            &start(&[KS, CS], Terms::NONE),
            &Meter::unlimited(),
            &stop,
        );
        assert_eq!(r.unwrap_err(), FitError::Cancelled);
    }
}
