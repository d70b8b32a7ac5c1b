//! Free-vibration tests: three estimates of frequency and damping, and whether they agree.
//!
//! From the release on, the decay is analysed three ways, each reported on its own:
//! the logarithmic decrement of the peaks ([`super::free_decay`]), the Hann spectrum's
//! peak and half-power width ([`super::half_power`]) and a least-squares damped sine
//! ([`super::damped_sine_fit`], started from the first available of the other two). Each
//! states the standard error of its damping ratio, derived from the data (see each
//! module).
//!
//! **Preferred estimate**: the headline `natural_frequency_hz`, `damped_frequency_hz` and
//! `damping_ratio` come from the estimate with the smallest standard error of ζ among those
//! that agree with at least one other (pairwise, with the tolerances below), or among all
//! when none agrees with another. An estimate that states no standard error ranks after
//! those that do (then the fit before the log decrement before the spectrum); an
//! unconverged fit, and a spectrum whose damping is not resolvable, take no part.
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
    let spectral = spectral_estimate(&spectrum, noise);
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

/// An estimate that can give the headline values.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    method: Method,
    natural_frequency_hz: f64,
    damped_frequency_hz: f64,
    damping_ratio: f64,
    damping_ratio_se: Option<f64>,
}

impl Candidate {
    /// Within the agreement tolerances of `other` in damped frequency and damping ratio.
    fn agrees_with(&self, other: &Self) -> bool {
        let within = |a: f64, b: f64, tolerance: f64| (a - b).abs() <= tolerance * a.min(b);
        within(
            self.damped_frequency_hz,
            other.damped_frequency_hz,
            FREQUENCY_TOLERANCE,
        ) && within(self.damping_ratio, other.damping_ratio, DAMPING_TOLERANCE)
    }
}

/// (method, f_n, f_d, ζ) of the preferred estimate (module doc).
fn headline(
    log: Option<&LogDecrement>,
    spectral: Option<&SpectralEstimate>,
    fit: Option<&DampedSineFit>,
) -> Option<(Method, f64, f64, f64)> {
    let candidates: Vec<Candidate> = [
        fit.filter(|f| f.converged).map(|f| Candidate {
            method: Method::DampedSineFit,
            natural_frequency_hz: f.natural_frequency_hz,
            damped_frequency_hz: f.damped_frequency_hz,
            damping_ratio: f.damping_ratio,
            damping_ratio_se: f.damping_ratio_se,
        }),
        log.and_then(|l| {
            Some(Candidate {
                method: Method::LogDecrement,
                natural_frequency_hz: l.natural_frequency_hz?,
                damped_frequency_hz: l.damped_frequency_hz?,
                damping_ratio: l.damping_ratio,
                damping_ratio_se: l.damping_ratio_se,
            })
        }),
        spectral.and_then(|s| {
            Some(Candidate {
                method: Method::Spectral,
                natural_frequency_hz: s.natural_frequency_hz?,
                damped_frequency_hz: s.damped_frequency_hz,
                damping_ratio: s.damping_ratio?,
                damping_ratio_se: s.damping_ratio_se,
            })
        }),
    ]
    .into_iter()
    .flatten()
    .collect();
    preferred(&candidates).map(|c| {
        (
            c.method,
            c.natural_frequency_hz,
            c.damped_frequency_hz,
            c.damping_ratio,
        )
    })
}

/// The candidate with the smallest standard error of ζ among those that agree with
/// another, or among all when none does; without errors, the first listed.
fn preferred(candidates: &[Candidate]) -> Option<&Candidate> {
    let agreeing: Vec<&Candidate> = candidates
        .iter()
        .filter(|c| {
            candidates
                .iter()
                .any(|o| o.method != c.method && c.agrees_with(o))
        })
        .collect();
    let pool = if agreeing.is_empty() {
        candidates.iter().collect()
    } else {
        agreeing
    };
    // `min_by` keeps the first of equals, so without errors the listed order decides.
    pool.into_iter().min_by(|a, b| {
        let rank = |c: &Candidate| c.damping_ratio_se.unwrap_or(f64::INFINITY);
        rank(a).total_cmp(&rank(b))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::damped_sine_fit::Termination;
    use crate::analysis::{AnalysisContext, analyse_displacement};
    use crate::model::excitation::{Excitation, Lift, Release};
    use crate::model::linear::simulate_all;
    use crate::model::modal::modal_table;
    use crate::model::params::Params;
    use crate::model::spec::{SimSpec, sample_count};
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};
    use std::f64::consts::TAU;

    /// Seeded standard normal deviates (Box–Muller).
    fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
        let mut uniform = || ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        let (a, b) = (uniform(), uniform());
        (-2.0 * a.ln()).sqrt() * (TAU * b).cos()
    }

    /// Seven significant figures, as Tracker's table copy writes them (`4.191000E1`).
    fn seven_figures(v: f64) -> f64 {
        if v == 0.0 {
            return 0.0;
        }
        let scale = 10f64.powi(6 - v.abs().log10().floor() as i32);
        (v * scale).round() / scale
    }

    /// A 4 s, 60 fps table copy in cm (taken as written) of `height_cm` of frame i, with
    /// 0.07 cm marking noise.
    fn table_copy(
        frames: usize,
        seed: u64,
        height_cm: impl Fn(usize) -> f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..frames)
            .map(|i| {
                let cm = height_cm(i) + 0.07 * gaussian(&mut rng);
                (seven_figures(i as f64 / 60.0), seven_figures(cm))
            })
            .unzip()
    }

    /// A 1-DOF body released from rest 18 cm above its 37 cm rest after `hold` still frames.
    fn released_body(f_n: f64, zeta: f64, hold: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let sigma = zeta * TAU * f_n;
        let omega_d = TAU * f_n * (1.0 - zeta * zeta).sqrt();
        table_copy(241 + hold, seed, |i| {
            let tau = i.saturating_sub(hold) as f64 / 60.0;
            let decay = (-sigma * tau).exp()
                * ((omega_d * tau).cos() + sigma / omega_d * (omega_d * tau).sin());
            37.0 + 18.0 * decay
        })
    }

    fn free(t: &[f64], z: &[f64]) -> FreeVibration {
        analyse_displacement(t, z, &AnalysisContext::free())
            .unwrap()
            .free
            .unwrap()
    }

    #[test]
    fn a_fit_that_stops_at_the_noise_floor_is_converged_and_preferred() {
        // The bench (m_s, k_s, lift) released from 55 cm to rest at 37 cm after 20 held
        // frames, simulated exactly; with these seeds the fit ends with no step lowering
        // the SSR, which was called "stalled" and gave the headline to a worse estimate.
        let cases = [
            (1.6, 400.0, Lift::Bench, 7),
            (1.6, 200.0, Lift::Body, 25),
            (1.6, 200.0, Lift::Bench, 24),
        ];
        for (m_s, k_s, lift, seed) in cases {
            let params = Params {
                m_s,
                k_s,
                ..Params::TABLE1
            };
            let excitation = Excitation::Release(Release {
                from_height_m: Some(0.55),
                rest_height_m: Some(0.37),
                displacement_m: None,
                lift,
            });
            let spec = SimSpec {
                params,
                initial: excitation.initial_state(&params).unwrap(),
                excitation,
                duration_s: 4.0,
                sample_rate_hz: 60.0,
                n_samples: sample_count(4.0, 60.0).unwrap(),
            };
            let z_s = simulate_all(&spec).z_s;
            let (t, z) = table_copy(z_s.len() + 20, seed, |i| {
                37.0 + 100.0 * z_s[i.saturating_sub(20)]
            });
            let body = modal_table(&params).body;
            let free = free(&t, &z);
            let fit = free.damped_sine_fit.unwrap();
            let case = format!("k_s {k_s}, {lift:?}, seed {seed}");
            assert!(fit.converged, "{case}: {fit:?}");
            assert_eq!(fit.termination, Termination::NoiseFloor, "{case}");
            assert_eq!(free.preferred_method, Some(Method::DampedSineFit), "{case}");
            let zeta = free.damping_ratio.unwrap();
            assert!(
                (zeta / body.damping_ratio - 1.0).abs() < 0.01,
                "{case}: ζ {zeta}"
            );
            let f = free.natural_frequency_hz.unwrap();
            assert!(
                (f / body.f_natural_hz - 1.0).abs() < 0.005,
                "{case}: {f} Hz"
            );
        }
    }

    #[test]
    fn every_estimate_states_a_standard_error_that_covers_the_truth() {
        // Over 40 seeds, |ζ − truth| ≤ 2 se should hold about 95 % of the time; at least
        // 80 % is asked of each estimator.
        for (f_n, zeta, hold) in [(1.7, 0.2, 20), (2.47, 0.15, 0)] {
            let mut covered = [0; 3];
            for seed in 0..40 {
                let (t, z) = released_body(f_n, zeta, hold, seed);
                let free = free(&t, &z);
                let fit = free.damped_sine_fit.unwrap();
                let log = free.log_decrement.unwrap();
                let spectral = free.spectral.unwrap();
                let estimates = [
                    (Some(fit.damping_ratio), fit.damping_ratio_se),
                    (Some(log.damping_ratio), log.damping_ratio_se),
                    (spectral.damping_ratio, spectral.damping_ratio_se),
                ];
                for (count, (value, se)) in covered.iter_mut().zip(estimates) {
                    let (value, se) = (value.unwrap(), se.unwrap());
                    assert!(se > 0.0 && se < 0.1 * zeta, "seed {seed}: se {se}");
                    *count += usize::from((value - zeta).abs() <= 2.0 * se);
                }
            }
            assert!(covered.iter().all(|&c| c >= 32), "{f_n} Hz: {covered:?}");
        }
    }

    fn candidate(method: Method, f_d: f64, zeta: f64, se: Option<f64>) -> Candidate {
        Candidate {
            method,
            natural_frequency_hz: f_d / (1.0 - zeta * zeta).sqrt(),
            damped_frequency_hz: f_d,
            damping_ratio: zeta,
            damping_ratio_se: se,
        }
    }

    #[test]
    fn estimates_agree_within_the_stated_tolerances() {
        let a = candidate(Method::LogDecrement, 1.70, 0.20, None);
        assert!(a.agrees_with(&candidate(Method::Spectral, 1.73, 0.229, None)));
        assert!(!a.agrees_with(&candidate(Method::Spectral, 1.74, 0.20, None)));
        assert!(!a.agrees_with(&candidate(Method::Spectral, 1.70, 0.231, None)));
    }

    #[test]
    fn the_most_certain_of_the_agreeing_estimates_is_preferred() {
        let fit = candidate(Method::DampedSineFit, 1.70, 0.200, Some(0.004));
        let log = candidate(Method::LogDecrement, 1.71, 0.190, Some(0.002));
        let odd = candidate(Method::Spectral, 1.90, 0.300, Some(0.001));
        let pick = |list: &[Candidate]| preferred(list).map(|c| c.method);
        assert_eq!(pick(&[fit, log, odd]), Some(Method::LogDecrement));
        // Alone, the odd one out is all there is.
        assert_eq!(pick(&[odd]), Some(Method::Spectral));
        // None agrees: the most certain of all; without errors the listed order.
        assert_eq!(pick(&[fit, odd]), Some(Method::Spectral));
        let no_se = candidate(Method::DampedSineFit, 1.70, 0.2, None);
        assert_eq!(pick(&[no_se, log]), Some(Method::LogDecrement));
        let log_no_se = candidate(Method::LogDecrement, 1.70, 0.2, None);
        assert_eq!(pick(&[no_se, log_no_se]), Some(Method::DampedSineFit));
    }
}
