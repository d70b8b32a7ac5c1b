//! What a fit is asked and what it answers: the track, the validated fit specification,
//! the estimates with their uncertainties, and why a fit could not run.
//!
//! Tracks are times [s] with absolute marker heights [m] in the track's frame; residuals
//! and RMS values are in metres, sums of squares in m². Free parameters keep the order the
//! request gave them, and every per-parameter output (names, estimates, correlations)
//! follows that order.

use super::parameter::{FitParam, FittedModel};
use crate::model::budget::Exceeded;
use crate::model::excitation::{Excitation, Lift};
use crate::model::params::Params;
use crate::model::terms::Terms;
use serde::Serialize;
use std::collections::BTreeMap;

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

/// Why a fit could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("fit cancelled")]
    Cancelled,
    /// The model cannot be simulated at the start values.
    #[error("the model cannot be simulated at the start values: choose others")]
    BadStart,
    /// The model the solver ended at cannot be simulated.
    #[error("the fitted model cannot be simulated")]
    Unsimulable,
    /// The job's budget ran out (see [`crate::model::budget`]).
    #[error(transparent)]
    OverBudget(#[from] Exceeded),
}
