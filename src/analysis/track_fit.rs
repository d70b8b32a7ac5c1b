//! Identification of a measured track as one step: the checks a track must pass before it
//! is fitted, and the fit itself (with the viscous against viscous + Coulomb comparison
//! when asked for). Used by fit jobs and by `quartercar fit` alike.

use super::identify::{
    FitError, FitOutcome, FitSpec, ModelChoice, Track, compare_models, fit_or_reuse,
};
use crate::model::budget::Meter;
use crate::model::series::MeasuredSeries;
use std::ops::ControlFlow;

/// The track of a measured series as slices, or why it cannot be fitted: `t` and `z_s`
/// of equal length (≥ 3 samples), `t` strictly increasing, every value finite. A `z_u`
/// with gaps (non-finite values) is left out rather than refused.
///
/// # Errors
/// A message saying what is wrong with the track.
pub fn track_of(series: &MeasuredSeries) -> Result<Track<'_>, String> {
    let (t, z_s) = (series.t.as_slice(), series.z_s.as_slice());
    if t.is_empty() || z_s.is_empty() {
        return Err("the experiment has no t and z_s channels".into());
    }
    let z_u = series.z_u.as_deref();
    if t.len() != z_s.len() || z_u.is_some_and(|z| z.len() != t.len()) || t.len() < 3 {
        return Err(
            "the experiment's channels have unequal lengths or fewer than 3 samples".into(),
        );
    }
    if t.windows(2)
        .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        || t.iter().chain(z_s).any(|v| !v.is_finite())
    {
        return Err(
            "the experiment's track is not strictly increasing in time or not finite".into(),
        );
    }
    Ok(Track {
        t,
        z_s,
        z_u: z_u.filter(|z| z.iter().all(|v| v.is_finite())),
    })
}

/// What identifying a track found: the requested fit and, when asked for, the model
/// choice.
#[derive(Debug, Clone, PartialEq)]
pub struct Identified {
    pub fit: FitOutcome,
    pub model_choice: Option<ModelChoice>,
}

/// Fits `spec` to `track`; with `compare`, fits the viscous and viscous + Coulomb models
/// first and reuses the one that is the requested fit. `report` gets the number of model
/// evaluations so far and may stop the fit.
///
/// # Errors
/// [`FitError::Cancelled`] when `report` breaks; [`FitError::OverBudget`] when the fits
/// need more than `meter` allows; the fit's own failures.
pub fn identify(
    track: Track<'_>,
    spec: &FitSpec,
    compare: bool,
    meter: &Meter,
    report: &dyn Fn(usize) -> ControlFlow<()>,
) -> Result<Identified, FitError> {
    let comparison = if compare {
        Some(compare_models(track, spec, meter, report)?)
    } else {
        None
    };
    let fit = fit_or_reuse(track, spec, comparison.as_ref(), meter, report)?;
    Ok(Identified {
        fit,
        model_choice: comparison.map(|c| c.choice),
    })
}
