//! Model choice: the linear viscous model against viscous + Coulomb friction on the same
//! track, by information criteria.
//!
//! With `m` residuals, `n` free parameters and the residual sum of squares RSS [m²]
//! (Gaussian errors): AIC = m·ln(RSS/m) + 2n and BIC = m·ln(RSS/m) + n·ln m. Friction
//! "explains the track" when the friction model's BIC is lower by more than 10 (very strong
//! evidence on the Kass–Raftery scale) and its `f_c_s` [N] exceeds twice its standard
//! error. `delta_bic` is BIC(viscous) − BIC(viscous + Coulomb): positive favours friction.

use super::parameter::FitParam;
use super::solver::fit;
use super::spec::{Estimate, FitError, FitOutcome, FitSpec, Track};
use super::staged::{fit_from_viscous, fit_staged};
use crate::model::budget::Meter;
use crate::model::params::STANDARD_GRAVITY;
use serde::Serialize;
use std::collections::BTreeMap;
use std::ops::ControlFlow;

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
    meter: &Meter,
    control: &dyn Fn(usize) -> ControlFlow<()>,
) -> Result<Comparison, FitError> {
    let (viscous_spec, coulomb_spec) = model_choice_specs(spec);
    let viscous = fit(track, &viscous_spec, meter, control)?;
    let coulomb = fit_from_viscous(track, &coulomb_spec, &viscous, meter, control)?;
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
    meter: &Meter,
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
    fit_staged(track, spec, meter, control)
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
    use crate::analysis::identify::test_support::{go, start, synthetic};
    use crate::model::params::Params;
    use crate::model::terms::Terms;

    use FitParam::{CS, KS, Offset, T0, Z0};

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
        let comparison = compare_models(track, &spec, &Meter::unlimited(), &go).unwrap();
        let with_friction =
            fit_or_reuse(track, &spec, Some(&comparison), &Meter::unlimited(), &go).unwrap();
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
            &fit(track, &viscous, &Meter::unlimited(), &go).unwrap(),
            &fit(track, &coulomb, &Meter::unlimited(), &go).unwrap(),
        );
        assert!(!choice.friction_explains_track, "{}", choice.verdict);
    }

    #[test]
    fn information_criteria_penalise_parameters() {
        let (aic1, bic1) = information_criteria(1.0, 100, 2);
        let (aic2, bic2) = information_criteria(1.0, 100, 3);
        assert!((aic2 - aic1 - 2.0).abs() < 1e-12);
        assert!((bic2 - bic1 - 100f64.ln()).abs() < 1e-12);
    }
}
