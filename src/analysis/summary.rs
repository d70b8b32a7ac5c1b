//! Summary numbers of the analysed segment.
//!
//! - `peak_to_peak_m`: max − min of z over the segment.
//! - `rms_m`: √(mean (z − level)²) over the segment, about the rest value (free tests) or
//!   the steady mean level (forced tests).
//! - Free tests only, with d_0 = z(release) − rest:
//!   - `overshoot`: the first extreme past the rest value on the other side of d_0 (the
//!     first trough for a lifted body), refined between samples, as a height in metres,
//!     its time in the record and the fraction of |d_0|;
//!   - `settling_time_s`: time after the release at which |z − rest| last leaves the band
//!     of ±2 % of |d_0| (linear between samples); `None` if the record ends outside it.
//!     Marking noise beyond the band delays it, so on noisy tracks read it with the
//!     `noise_rms_m` of the analysis in mind.

use serde::Serialize;

use super::peaks::lobe_peaks;
use super::segment::Release;
use super::timebase::Timebase;

/// Settling band as a fraction of the initial displacement.
pub const SETTLING_BAND_FRACTION: f64 = 0.02;

/// The first overshoot of a free decay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Overshoot {
    /// Height past the rest value (m) (> 0).
    pub value_m: f64,
    /// value_m / |initial displacement|.
    pub fraction: f64,
    /// When it occurs, in the record's time (s).
    pub time_s: f64,
}

/// Summary numbers of the analysed segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    pub peak_to_peak_m: f64,
    pub rms_m: f64,
    pub overshoot: Option<Overshoot>,
    /// Time after the release to stay within the settling band (s).
    pub settling_time_s: Option<f64>,
    /// Half-width of the settling band, 2 % of |initial displacement| (m).
    pub settling_band_m: Option<f64>,
}

/// Peak-to-peak and RMS about `level` of `z`; no overshoot or settling.
pub(crate) fn summarise(z: &[f64], level: f64) -> Summary {
    let (lo, hi) = z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let rms = (z.iter().map(|v| (v - level).powi(2)).sum::<f64>() / z.len() as f64).sqrt();
    Summary {
        peak_to_peak_m: hi - lo,
        rms_m: rms,
        overshoot: None,
        settling_time_s: None,
        settling_band_m: None,
    }
}

/// The summary of a free test from `release` about `rest`, with noise σ `noise` (m).
pub(crate) fn free_summary(tb: &Timebase, release: &Release, rest: f64, noise: f64) -> Summary {
    let start = release.index;
    let initial = release.level_m - rest;
    let a0 = initial.abs();
    let mut summary = summarise(&tb.z[start..], rest);
    if !(a0.is_finite() && a0 > 0.0) {
        return summary;
    }
    let away = if initial < 0.0 { 1.0 } else { -1.0 };
    let hysteresis = (3.0 * noise).max(1e-9 * a0);
    summary.overshoot = lobe_peaks(&tb.z, (tb.t0, tb.dt), start, (rest, away), hysteresis)
        .first()
        .map(|p| Overshoot {
            value_m: p.amplitude,
            fraction: p.amplitude / a0,
            time_s: p.time_s,
        });
    let band = SETTLING_BAND_FRACTION * a0;
    summary.settling_band_m = Some(band);
    let deviation = |i: usize| (tb.z[i] - rest).abs();
    let last_outside = (start..tb.z.len()).rev().find(|&i| deviation(i) > band);
    summary.settling_time_s = last_outside.filter(|&i| i + 1 < tb.z.len()).map(|i| {
        let u = (deviation(i) - band) / (deviation(i) - deviation(i + 1));
        tb.time(i) + u * tb.dt - tb.time(start)
    });
    summary
}
