//! The staged friction fit: viscous first, then Coulomb friction from that optimum, from
//! several friction starts.
//!
//! Friction forces are in newtons; the starts are the given value and 0.1, 1, 3 and 10 % of
//! the body weight `m_s·g`. The fit with the lowest residual sum of squares [m²] wins;
//! iterations and evaluations add up over every stage.

use super::choice::model_choice_specs;
use super::parameter::{FitParam, FittedModel};
use super::residuals::{Model, rms, simulation_rate_hz};
use super::solver::fit;
use super::spec::{FitError, FitOutcome, FitSpec, Track};
use crate::model::budget::Meter;
use crate::model::params::STANDARD_GRAVITY;
use std::ops::ControlFlow;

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
    meter: &Meter,
    control: &dyn Fn(usize) -> ControlFlow<()>,
) -> Result<FitOutcome, FitError> {
    if !spec.free.iter().any(|p| p.is_friction()) {
        return fit(track, spec, meter, control);
    }
    let (viscous, _) = model_choice_specs(spec);
    let first = fit(track, &viscous, meter, control)?;
    fit_from_viscous(track, spec, &first, meter, control)
}

/// The second stage of [`fit_staged`], from the viscous fit `first`.
pub(super) fn fit_from_viscous(
    track: Track<'_>,
    spec: &FitSpec,
    first: &FitOutcome,
    meter: &Meter,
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
        let out = match fit(track, &clamp_friction(start), meter, control) {
            Ok(out) => out,
            Err(e @ (FitError::Cancelled | FitError::OverBudget(_))) => return Err(e),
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
    if let Some(before) = rms_at_start(track, spec, meter)? {
        out.rms_before_m = before;
    }
    out.iterations = iterations;
    out.evaluations = evaluations;
    Ok(out)
}

/// RMS residual of `spec` at its start values [m].
fn rms_at_start(track: Track<'_>, spec: &FitSpec, meter: &Meter) -> Result<Option<f64>, FitError> {
    let model = Model {
        track,
        spec,
        transforms: Vec::new(),
        rate_hz: simulation_rate_hz(track.t),
        meter,
    };
    Ok(model.residuals(&model.apply(&[]))?.map(|r| rms(&r)))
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
