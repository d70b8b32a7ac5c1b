//! Logarithmic decrement of a free decay from its successive peaks.
//!
//! The peaks are taken on the side of the initial displacement (the positive peaks for a
//! body lifted and released; the negative ones for a body pushed down), as heights a_k
//! above the rest value:
//!
//! - one peak per lobe after the release (`peaks`, hysteresis 3σ), refined
//!   between samples by a parabola;
//! - peaks are used while they are reliable: above the noise floor max(5σ, 10⁻⁶·|d_0|)
//!   (d_0 the initial displacement), smaller than the previous one, and spaced within
//!   ±30 % of the first spacing;
//! - the release itself is a turning point of the track but, on a 2-DOF bench, not of the
//!   body mode alone: in the reference ground-step response the wheel hop shifts it, and
//!   the ratio release/first peak is 3.63 against 4.05 for every later pair. So it is
//!   used as peak 0 (the held level, or the initial extreme) only when fewer than two
//!   lobe peaks are reliable.
//!
//! ln a_k is fitted against k by least squares with weights a_k² (the inverse variance of
//! ln a_k under additive noise), so δ = −slope, and ζ = δ/√(4π² + δ²). The damped period
//! T_d is the least-squares slope of the peak times against k (a release peak is left out
//! of it when a hold hides the exact instant), f_d = 1/T_d and f_n = f_d/√(1 − ζ²).
//!
//! **Standard errors.** A peak height a_k is read with the marking noise σ of the track,
//! so ln a_k has the standard error σ/a_k, and the weighted slope has
//! se_noise(δ) = σ/√(Σ a_k²(k − k̄)²) (k̄ the a²-weighted mean of k). The scatter of the
//! peaks about the fitted line gives a second figure, se_scatter(δ) = √(s²/Σ a_k²(k − k̄)²)
//! with s² = Σ a_k²r_k²/(n − 2), which also holds what the noise does not explain (a second
//! mode, friction); it needs three peaks. The reported se(δ) is the larger of the two, and
//! se(ζ) = se(δ)·dζ/dδ = se(δ)·4π²/(4π² + δ²)^{3/2}. The period's standard error comes
//! from the scatter of the peak times about their line (three times at least), and
//! se(f_d) = se(T_d)/T_d².

use std::f64::consts::TAU;

use serde::Serialize;

use super::finite;
use super::lsq::{LineFit, fit_line};
use super::peaks::lobe_peaks;
use super::segment::{Release, SegmentBasis};
use super::timebase::Timebase;

/// Log-decrement estimate of a free decay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogDecrement {
    /// δ = ln(a_k/a_{k+1}), per cycle.
    pub logarithmic_decrement: f64,
    pub logarithmic_decrement_se: Option<f64>,
    /// ζ = δ/√(4π² + δ²).
    pub damping_ratio: f64,
    /// Standard error of ζ (module doc).
    pub damping_ratio_se: Option<f64>,
    /// 1/T_d from the peak spacing (Hz).
    pub damped_frequency_hz: Option<f64>,
    /// Standard error of f_d, from the scatter of the peak times (Hz).
    pub damped_frequency_se_hz: Option<f64>,
    /// f_d/√(1 − ζ²) (Hz).
    pub natural_frequency_hz: Option<f64>,
    /// Number of peaks in the fit.
    pub peaks_used: usize,
    /// Times of those peaks (s).
    pub peak_times_s: Vec<f64>,
    /// Heights of those peaks above the rest value, on the side of the release (m).
    pub peak_amplitudes_m: Vec<f64>,
    /// Peaks below this are not used (m).
    pub noise_floor_m: f64,
}

/// The reliable peaks of a free decay.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DecayPeaks {
    pub times_s: Vec<f64>,
    /// Heights above rest on the release side (m), decreasing.
    pub amplitudes_m: Vec<f64>,
    /// Whether `times_s[0]` is a true peak time (not a release hidden by a hold).
    pub first_time_exact: bool,
    pub noise_floor_m: f64,
    /// Standard error of one peak height: the marking noise σ (m).
    pub height_se_m: f64,
}

/// Collects the reliable peaks after `release` (see the module doc).
pub(crate) fn decay_peaks(tb: &Timebase, release: &Release, rest: f64, noise: f64) -> DecayPeaks {
    let initial = release.level_m - rest;
    let sign = if initial < 0.0 { -1.0 } else { 1.0 };
    let a0 = initial.abs();
    let noise_floor_m = (5.0 * noise).max(1e-6 * a0);
    let hysteresis = (3.0 * noise).max(1e-9 * a0);
    let later = lobe_peaks(
        &tb.z,
        (tb.t0, tb.dt),
        release.index,
        (rest, sign),
        hysteresis,
    );
    let mut times_s: Vec<f64> = Vec::new();
    let mut amplitudes_m: Vec<f64> = Vec::new();
    for p in later {
        let reliable = match (times_s.as_slice(), amplitudes_m.last()) {
            ([], _) => true,
            ([first, second, ..], Some(&last_a)) => {
                let spacing = p.time_s - times_s[times_s.len() - 1];
                p.amplitude < last_a && (spacing / (second - first) - 1.0).abs() <= 0.3
            }
            (_, last_a) => last_a.is_some_and(|&a| p.amplitude < a),
        };
        if p.amplitude <= noise_floor_m || p.amplitude >= a0 || !reliable {
            break;
        }
        times_s.push(p.time_s);
        amplitudes_m.push(p.amplitude);
    }
    let includes_release = amplitudes_m.len() < 2;
    if includes_release {
        times_s.insert(0, tb.time(release.index));
        amplitudes_m.insert(0, a0);
    }
    DecayPeaks {
        times_s,
        amplitudes_m,
        first_time_exact: !includes_release || release.basis != SegmentBasis::ReleaseAfterHold,
        noise_floor_m,
        height_se_m: noise,
    }
}

/// ln a_k ≈ intercept + slope·k, weighted by a_k²; `None` for fewer than two peaks.
pub(crate) fn exponential_fit(amplitudes_m: &[f64]) -> Option<LineFit> {
    let k: Vec<f64> = (0..amplitudes_m.len()).map(|k| k as f64).collect();
    let ln_a: Vec<f64> = amplitudes_m.iter().map(|a| a.ln()).collect();
    let weights: Vec<f64> = amplitudes_m.iter().map(|a| a * a).collect();
    fit_line(&k, &ln_a, Some(&weights))
}

/// se(δ): the larger of the noise figure σ/√(Σ a_k²(k − k̄)²) and the scatter figure
/// `scatter_se` of the weighted line fit (module doc); `None` when neither is known.
fn decrement_se(amplitudes_m: &[f64], height_se_m: f64, scatter_se: Option<f64>) -> Option<f64> {
    let weights = amplitudes_m.iter().map(|a| a * a);
    let sum_w: f64 = weights.clone().sum();
    let mean_k = weights
        .clone()
        .enumerate()
        .map(|(k, w)| w * k as f64)
        .sum::<f64>()
        / sum_w;
    let spread: f64 = weights
        .enumerate()
        .map(|(k, w)| w * (k as f64 - mean_k).powi(2))
        .sum();
    let noise_se = finite(height_se_m / spread.sqrt()).filter(|se| *se > 0.0);
    match (noise_se, scatter_se.and_then(finite)) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

/// The log-decrement estimate; `None` without two reliable peaks or without decay.
pub(crate) fn log_decrement(peaks: &DecayPeaks) -> Option<LogDecrement> {
    let fit = exponential_fit(&peaks.amplitudes_m)?;
    let delta = -fit.slope;
    if !(delta.is_finite() && delta > 0.0) {
        return None;
    }
    let zeta = delta / (TAU * TAU + delta * delta).sqrt();
    let delta_se = decrement_se(&peaks.amplitudes_m, peaks.height_se_m, fit.slope_se);
    let skip = usize::from(!peaks.first_time_exact && peaks.times_s.len() >= 3);
    let index: Vec<f64> = (skip..peaks.times_s.len()).map(|k| k as f64).collect();
    let period = fit_line(&index, &peaks.times_s[skip..], None);
    let damped_frequency_hz = period
        .and_then(|p| finite(1.0 / p.slope))
        .filter(|f| *f > 0.0);
    let damped_frequency_se_hz = period
        .zip(damped_frequency_hz)
        .and_then(|(p, f)| p.slope_se.and_then(|se| finite(se * f * f)));
    Some(LogDecrement {
        logarithmic_decrement: delta,
        logarithmic_decrement_se: delta_se,
        damping_ratio: zeta,
        damping_ratio_se: delta_se
            .and_then(|se| finite(se * TAU * TAU / (TAU * TAU + delta * delta).powf(1.5))),
        damped_frequency_hz,
        damped_frequency_se_hz,
        natural_frequency_hz: damped_frequency_hz.map(|f| f / (1.0 - zeta * zeta).sqrt()),
        peaks_used: peaks.amplitudes_m.len(),
        peak_times_s: peaks.times_s.clone(),
        peak_amplitudes_m: peaks.amplitudes_m.clone(),
        noise_floor_m: peaks.noise_floor_m,
    })
}
