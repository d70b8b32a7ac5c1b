//! Free-vibration tests: three estimates of frequency and damping, and whether they agree.
//!
//! From the release on, the decay is analysed three ways, each reported on its own:
//! the logarithmic decrement of the peaks ([`super::free_decay`]), the Hann spectrum's
//! peak and half-power width ([`super::half_power`]) and a least-squares damped sine
//! ([`super::damped_sine_fit`], started from the first available of the other two). The
//! headline `natural_frequency_hz`, `damped_frequency_hz` and `damping_ratio` come from the
//! fit when it converged, else from the log decrement, else from the spectrum.
//!
//! **Agreement**: the methods agree when their damped frequencies are within 2 % of each
//! other ((max − min)/min ≤ 0.02) and their damping ratios (where given) within 15 %
//! ((max − min)/min ≤ 0.15). Damped frequencies are compared because all three measure
//! f_d directly; an unconverged fit takes no part.

use serde::Serialize;

use super::damped_sine_fit::{DampedSineFit, fit_damped_sine};
use super::free_decay::{LogDecrement, decay_peaks, log_decrement};
use super::friction::{DecayClassification, classify_decay};
use super::half_power::{SpectralEstimate, spectral_estimate};
use super::segment::{Segment, SegmentBasis, find_release, free_rest_value, tail_excursion};
use super::spectrum::PaddedSpectrum;
use super::summary::{Summary, free_summary};
use super::timebase::Timebase;
use super::{AnalysisContext, Warning, finite};

/// Agreement tolerance on the damped frequency, relative.
pub const FREQUENCY_TOLERANCE: f64 = 0.02;
/// Agreement tolerance on the damping ratio, relative.
pub const DAMPING_TOLERANCE: f64 = 0.15;

/// One of the three estimators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    LogDecrement,
    Spectral,
    DampedSineFit,
}

/// Whether the estimates agree (tolerances in the module doc).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Agreement {
    /// The estimates compared.
    pub methods: Vec<Method>,
    /// (max − min)/min of their damped frequencies.
    pub damped_frequency_spread: f64,
    /// (max − min)/min of their damping ratios, when at least two give one.
    pub damping_ratio_spread: Option<f64>,
    pub frequency_tolerance: f64,
    pub damping_tolerance: f64,
    pub agree: bool,
}

/// The free-vibration results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FreeVibration {
    /// Release instant (s).
    pub release_time_s: f64,
    /// Displacement at the release relative to the rest value (m).
    pub initial_displacement_m: f64,
    /// Headline values, from `preferred_method`.
    pub natural_frequency_hz: Option<f64>,
    pub damped_frequency_hz: Option<f64>,
    pub damping_ratio: Option<f64>,
    pub preferred_method: Option<Method>,
    pub log_decrement: Option<LogDecrement>,
    pub spectral: Option<SpectralEstimate>,
    pub damped_sine_fit: Option<DampedSineFit>,
    pub agreement: Option<Agreement>,
    /// Viscous or Coulomb decay.
    pub decay: Option<DecayClassification>,
}

/// Everything a free test gives.
pub(crate) struct FreeAnalysis {
    pub rest_value: f64,
    pub segment: Segment,
    pub spectrum: PaddedSpectrum,
    pub summary: Summary,
    pub free: FreeVibration,
}

/// Analyses a free test on `tb` with marking noise σ = `noise` (m).
pub(crate) fn analyse_free(
    tb: &Timebase,
    noise: f64,
    ctx: &AnalysisContext,
    warnings: &mut Vec<Warning>,
) -> FreeAnalysis {
    let rest = free_rest_value(&tb.z);
    let release = find_release(&tb.z, noise);
    let initial = release.level_m - rest;
    if release.basis == SegmentBasis::NoReleaseFound {
        warnings.push(Warning::new(
            "no_release_found",
            "no clear departure from the initial value; the whole record is analysed",
        ));
    }
    if tail_excursion(&tb.z, rest) > 0.1 * initial.abs() {
        warnings.push(Warning::new(
            "not_settled",
            "the motion has not died out in the last 20 % of the record, so the rest value \
             (their median) may be off",
        ));
    }
    let segment = Segment::from_uniform(tb, release.index, release.basis);
    let spectrum = PaddedSpectrum::new(&tb.z[release.index..], tb.dt, rest);
    let spectral = spectral_estimate(&spectrum);
    if spectral.is_some_and(|s| s.damping_ratio.is_none()) {
        warnings.push(Warning::new(
            "damping_not_resolvable",
            "the spectral peak is not measurably wider than the window's own; no spectral damping",
        ));
    }
    let peaks = decay_peaks(tb, &release, rest, noise);
    let log = log_decrement(&peaks);
    if log.is_none() {
        warnings.push(Warning::new(
            "too_few_peaks",
            format!(
                "{} decaying peak(s) above the noise floor {:.2e} m; no log decrement",
                peaks.amplitudes_m.len(),
                peaks.noise_floor_m
            ),
        ));
    }
    let fit = fit_from_starts(tb, &segment, log.as_ref(), spectral.as_ref());
    match &fit {
        None => warnings.push(Warning::new(
            "fit_failed",
            "the damped-sine fit could not be started",
        )),
        Some(f) if !f.converged => warnings.push(Warning::new(
            "fit_not_converged",
            format!(
                "the damped-sine fit stopped without converging ({:?})",
                f.termination
            ),
        )),
        Some(_) => {}
    }
    let agreement = agreement(
        log.as_ref(),
        spectral.as_ref(),
        fit.as_ref().filter(|f| f.converged),
    );
    if agreement.as_ref().is_some_and(|a| !a.agree) {
        warnings.push(Warning::new(
            "methods_disagree",
            "the log decrement, spectral and fitted estimates differ by more than 2 % in \
             frequency or 15 % in damping ratio",
        ));
    }
    let headline = headline(log.as_ref(), spectral.as_ref(), fit.as_ref());
    let decay = classify_decay(&peaks.amplitudes_m, ctx.params.as_ref());
    let summary = free_summary(tb, &release, rest, noise);
    FreeAnalysis {
        rest_value: rest,
        segment,
        spectrum,
        summary,
        free: FreeVibration {
            release_time_s: segment.start_s,
            initial_displacement_m: initial,
            natural_frequency_hz: headline.map(|h| h.1),
            damped_frequency_hz: headline.map(|h| h.2),
            damping_ratio: headline.map(|h| h.3),
            preferred_method: headline.map(|h| h.0),
            log_decrement: log,
            spectral,
            damped_sine_fit: fit,
            agreement,
            decay,
        },
    }
}

/// The fit started from the log decrement, else (or if that does not converge) from the
/// spectrum.
fn fit_from_starts(
    tb: &Timebase,
    segment: &Segment,
    log: Option<&LogDecrement>,
    spectral: Option<&SpectralEstimate>,
) -> Option<DampedSineFit> {
    let range = tb.original_range(segment.start_s, segment.end_s);
    let (t, z) = (&tb.sample_t[range.clone()], &tb.sample_z[range]);
    let from_log = log.and_then(|l| l.natural_frequency_hz.map(|f| (f, l.damping_ratio)));
    let from_spectrum = spectral.map(|s| {
        let zeta = s.damping_ratio.unwrap_or(0.05);
        (s.damped_frequency_hz / (1.0 - zeta * zeta).sqrt(), zeta)
    });
    let first = from_log
        .or(from_spectrum)
        .and_then(|start| fit_damped_sine(t, z, segment.start_s, start));
    match (&first, from_log, from_spectrum) {
        (Some(f), _, _) if f.converged => first,
        (_, Some(_), Some(start)) => fit_damped_sine(t, z, segment.start_s, start)
            .filter(|f| f.converged)
            .or(first),
        _ => first,
    }
}

/// (method, f_n, f_d, ζ) of the preferred estimate.
fn headline(
    log: Option<&LogDecrement>,
    spectral: Option<&SpectralEstimate>,
    fit: Option<&DampedSineFit>,
) -> Option<(Method, f64, f64, f64)> {
    fit.filter(|f| f.converged)
        .map(|f| {
            (
                Method::DampedSineFit,
                f.natural_frequency_hz,
                f.damped_frequency_hz,
                f.damping_ratio,
            )
        })
        .or_else(|| {
            log.and_then(|l| {
                Some((
                    Method::LogDecrement,
                    l.natural_frequency_hz?,
                    l.damped_frequency_hz?,
                    l.damping_ratio,
                ))
            })
        })
        .or_else(|| {
            spectral.and_then(|s| {
                Some((
                    Method::Spectral,
                    s.natural_frequency_hz?,
                    s.damped_frequency_hz,
                    s.damping_ratio?,
                ))
            })
        })
}

fn agreement(
    log: Option<&LogDecrement>,
    spectral: Option<&SpectralEstimate>,
    fit: Option<&DampedSineFit>,
) -> Option<Agreement> {
    let candidates = [
        log.and_then(|l| {
            l.damped_frequency_hz
                .map(|f| (Method::LogDecrement, f, Some(l.damping_ratio)))
        }),
        spectral.map(|s| (Method::Spectral, s.damped_frequency_hz, s.damping_ratio)),
        fit.map(|f| {
            (
                Method::DampedSineFit,
                f.damped_frequency_hz,
                Some(f.damping_ratio),
            )
        }),
    ];
    let present: Vec<_> = candidates.into_iter().flatten().collect();
    if present.len() < 2 {
        return None;
    }
    // (max − min)/min; `None` when min is 0 (only a damping ratio can be).
    let spread = |values: &[f64]| {
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        finite((hi - lo) / lo)
    };
    let frequencies: Vec<f64> = present.iter().map(|p| p.1).collect();
    let dampings: Vec<f64> = present.iter().filter_map(|p| p.2).collect();
    let frequency_spread = spread(&frequencies)?;
    let damping_spread = (dampings.len() >= 2).then(|| spread(&dampings)).flatten();
    let damping_agrees = match damping_spread {
        Some(s) => s <= DAMPING_TOLERANCE,
        None => dampings.len() < 2,
    };
    Some(Agreement {
        methods: present.iter().map(|p| p.0).collect(),
        damped_frequency_spread: frequency_spread,
        damping_ratio_spread: damping_spread,
        frequency_tolerance: FREQUENCY_TOLERANCE,
        damping_tolerance: DAMPING_TOLERANCE,
        agree: frequency_spread <= FREQUENCY_TOLERANCE && damping_agrees,
    })
}
