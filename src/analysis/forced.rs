//! Forced (cam or harmonic) tests: amplitude and phase of the steady state.
//!
//! The excitation frequency f is the one given in the context (e.g. cam rpm/60 × lobes)
//! or else the interpolated spectral peak of the steady segment. On the steady segment
//! ([`super::segment`]) z is fitted by linear least squares with
//!
//! z(t) ≈ offset + a·sin(2πft) + b·cos(2πft) = offset + A·sin(2πft + φ),
//!
//! A = √(a² + b²), φ = atan2(b, a), using the record's own time axis (t = 0 is the
//! record's t = 0, not the segment start).
//!
//! **Phase convention**: φ in degrees, in (−180°, 180°], is the phase of the response
//! relative to a sine that starts at t = 0; positive leads, negative lags. A simulation
//! driven by z_r = Z·sin(2πft) from t = 0 therefore gives the phase of z_s/z_r, the sign
//! convention of `reference.json` (−121.96° at 2.9 Hz for the Table 1 bench). Standard
//! errors come from the fit's covariance by the delta method. With the road amplitude Z
//! known, `amplitude_ratio` = A/Z is the measured |z_s/z_r| to set against the model's.

use serde::Serialize;

use super::lsq::{fit_linear, solve_linear};
use super::segment::{Segment, SegmentBasis, find_steady_state};
use super::spectral_peak::padded_peak;
use super::spectrum::PeakReading;
use super::timebase::Timebase;
use super::{AnalysisContext, Warning, finite};
use crate::model::oscillator::for_each_phasor_block;

/// Where the analysed excitation frequency came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrequencySource {
    /// `excitation_frequency_hz` of the context.
    Given,
    /// The interpolated spectral peak of the steady segment.
    SpectralPeak,
}

/// The steady-state response of a forced test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForcedResponse {
    /// Frequency of the fitted sine (Hz).
    pub frequency_hz: f64,
    pub frequency_source: FrequencySource,
    /// Interpolated spectral peak of the steady segment (Hz).
    pub spectral_peak_hz: Option<f64>,
    /// Steady-state amplitude A (m).
    pub amplitude_m: f64,
    pub amplitude_se_m: Option<f64>,
    /// Phase φ relative to sin(2πft) from t = 0 (deg), positive = leads.
    pub phase_deg: f64,
    pub phase_se_deg: Option<f64>,
    /// Mean level of the steady state (the fit's offset) (m).
    pub offset_m: f64,
    /// RMS of the fit residuals (m).
    pub residual_rms_m: f64,
    /// Whole excitation cycles in the steady segment.
    pub cycles_used: f64,
    /// Road input amplitude from the context (m).
    pub road_amplitude_m: Option<f64>,
    /// A / road amplitude: the measured |z_s/z_r|.
    pub amplitude_ratio: Option<f64>,
}

/// A sine of known frequency plus offset, fitted by linear least squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SineFit {
    pub offset: f64,
    pub amplitude: f64,
    pub amplitude_se: Option<f64>,
    /// φ = atan2(b, a) (rad).
    pub phase_rad: f64,
    pub phase_se_rad: Option<f64>,
    pub residual_rms: f64,
}

/// Fits offset + a·sin 2πft + b·cos 2πft to the `n` samples `sample(i) = (t_i, z_i)`.
#[cfg(test)]
pub(crate) fn fit_sine(
    n: usize,
    sample: impl Fn(usize) -> (f64, f64),
    frequency_hz: f64,
) -> Option<SineFit> {
    let omega = std::f64::consts::TAU * frequency_hz;
    fit_phasors(n, |i| {
        let (t, z) = sample(i);
        ((omega * t).sin_cos(), z)
    })
}

/// The phasor (a, b) of offset + a·sin 2πft + b·cos 2πft fitted to the `n` samples
/// `row(i)` of [`fit_phasors`], without its uncertainties (one pass over the samples).
pub(crate) fn phasor_coefficients(
    n: usize,
    row: impl Fn(usize) -> ((f64, f64), f64),
) -> Option<(f64, f64)> {
    let [a, b, _] = solve_linear::<3>(n, |i| {
        let ((s, c), z) = row(i);
        ([s, c, 1.0], z)
    })?;
    Some((a, b))
}

/// Fits offset + a·sin 2πft + b·cos 2πft to the `n` samples `row(i) = ((sin 2πft_i,
/// cos 2πft_i), z_i)`.
pub(crate) fn fit_phasors(n: usize, row: impl Fn(usize) -> ((f64, f64), f64)) -> Option<SineFit> {
    let fit = fit_linear::<3>(n, |i| {
        let ((s, c), z) = row(i);
        ([s, c, 1.0], z)
    })?;
    let [a, b, offset] = fit.coefficients;
    let amplitude = a.hypot(b);
    let (amplitude_se, phase_se_rad) = match fit.covariance {
        Some(cov) if amplitude > 0.0 => {
            let (vaa, vbb, vab) = (cov[(0, 0)], cov[(1, 1)], cov[(0, 1)]);
            let a2 = amplitude * amplitude;
            let var_amp = (a * a * vaa + b * b * vbb + 2.0 * a * b * vab) / a2;
            let var_phase = (b * b * vaa + a * a * vbb - 2.0 * a * b * vab) / (a2 * a2);
            (
                Some(var_amp.max(0.0).sqrt()),
                Some(var_phase.max(0.0).sqrt()),
            )
        }
        _ => (None, None),
    };
    Some(SineFit {
        offset,
        amplitude,
        amplitude_se,
        phase_rad: b.atan2(a),
        phase_se_rad,
        residual_rms: fit.residual_rms,
    })
}

/// Largest |2πf·(t − t_k)| (rad) by which [`GridWave::at`] turns the phasor of the grid
/// time t_k by series (truncation error below 2e-21); farther times get their own `sin_cos`.
const NEAR_GRID_RAD: f64 = 1e-3;

/// sin 2πft and cos 2πft at the uniform times t_k = t0 + k·dt of a [`Timebase`], by the
/// phasor recurrence of [`crate::model::oscillator`] (within ~1e-13 of `sin_cos`) instead
/// of a `sin_cos` per sample and fit.
pub(crate) struct GridWave {
    omega: f64,
    t0: f64,
    dt: f64,
    sin: Vec<f64>,
    cos: Vec<f64>,
}

impl GridWave {
    pub(crate) fn new(tb: &Timebase, frequency_hz: f64) -> Self {
        let omega = std::f64::consts::TAU * frequency_hz;
        let n = tb.z.len();
        let (mut sin, mut cos) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for_each_phasor_block(0..n, omega * tb.dt, omega * tb.t0, |_, s, c| {
            sin.extend_from_slice(s);
            cos.extend_from_slice(c);
        });
        Self {
            omega,
            t0: tb.t0,
            dt: tb.dt,
            sin,
            cos,
        }
    }

    /// (sin 2πft, cos 2πft) at the uniform time t_k.
    pub(crate) fn on_grid(&self, k: usize) -> (f64, f64) {
        (self.sin[k], self.cos[k])
    }

    /// (sin 2πft, cos 2πft) at time `t` (s), an original sample's time next to t_k: the
    /// phasor at t_k turned by x = 2πf·(t − t_k) when |x| ≤ [`NEAR_GRID_RAD`]
    /// (sin x and cos x by their series through x⁵ and x⁴), else `sin_cos` of 2πft.
    pub(crate) fn at(&self, k: usize, t: f64) -> (f64, f64) {
        if k < self.sin.len() {
            let x = self.omega * (t - (self.t0 + k as f64 * self.dt));
            if x == 0.0 {
                return self.on_grid(k);
            }
            if x.abs() <= NEAR_GRID_RAD {
                let x2 = x * x;
                let sx = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0));
                let cx = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0);
                let (s, c) = self.on_grid(k);
                return (s * cx + c * sx, c * cx - s * sx);
            }
        }
        (self.omega * t).sin_cos()
    }
}

/// Everything a forced test gives: the analysed segment, its spectrum's peak and the
/// response.
pub(crate) struct ForcedAnalysis {
    pub segment: Segment,
    pub spectrum: PeakReading,
    pub response: Option<ForcedResponse>,
}

/// Analyses a forced test on `tb` with marking noise σ = `noise` (m).
pub(crate) fn analyse_forced(
    tb: &Timebase,
    noise: f64,
    ctx: &AnalysisContext,
    warnings: &mut Vec<Warning>,
) -> ForcedAnalysis {
    let mean_of = |z: &[f64]| z.iter().sum::<f64>() / z.len() as f64;
    let first_guess = ctx.excitation_frequency_hz.or_else(|| {
        padded_peak(&tb.z, tb.dt, mean_of(&tb.z))
            .peak
            .map(|(_, p)| p.frequency_hz)
    });
    let steady = first_guess.map(|f| find_steady_state(tb, f, noise));
    let start = steady.map_or(0, |s| s.start);
    let basis = steady.map_or(SegmentBasis::WholeRecord, |s| s.basis);
    if basis == SegmentBasis::WholeRecord {
        warnings.push(Warning::new(
            "no_steady_state",
            "no steady state could be told apart from a transient; the whole record is analysed",
        ));
    }
    let segment = Segment::from_uniform(tb, start, basis);
    let steady_z = &tb.z[start..];
    let spectrum = padded_peak(steady_z, tb.dt, mean_of(steady_z));
    let spectral_peak_hz = spectrum.peak.map(|(_, p)| p.frequency_hz);
    let (frequency_hz, frequency_source) = match (ctx.excitation_frequency_hz, spectral_peak_hz) {
        (Some(f), _) => (f, FrequencySource::Given),
        (None, Some(f)) => (f, FrequencySource::SpectralPeak),
        (None, None) => {
            warnings.push(Warning::new(
                "no_excitation_frequency",
                "no excitation frequency was given and the spectrum has no peak",
            ));
            return ForcedAnalysis {
                segment,
                spectrum,
                response: None,
            };
        }
    };
    if let (FrequencySource::Given, Some(peak)) = (frequency_source, spectral_peak_hz)
        && (peak / frequency_hz - 1.0).abs() > 0.02
    {
        warnings.push(Warning::new(
            "excitation_frequency_mismatch",
            format!(
                "the given excitation frequency {frequency_hz:.4} Hz differs from the \
                 spectral peak {peak:.4} Hz by more than 2 %"
            ),
        ));
    }
    let range = tb.original_range(segment.start_s, segment.end_s);
    let wave = GridWave::new(tb, frequency_hz);
    let fit = fit_phasors(range.len(), |i| {
        let k = range.start + i;
        (wave.at(k, tb.sample_t[k]), tb.sample_z[k])
    });
    let Some(fit) = fit else {
        warnings.push(Warning::new(
            "sine_fit_failed",
            "the steady-state sine fit is singular",
        ));
        return ForcedAnalysis {
            segment,
            spectrum,
            response: None,
        };
    };
    let amplitude_ratio = ctx.road_amplitude_m.and_then(|r| finite(fit.amplitude / r));
    let response = ForcedResponse {
        frequency_hz,
        frequency_source,
        spectral_peak_hz,
        amplitude_m: fit.amplitude,
        amplitude_se_m: fit.amplitude_se.and_then(finite),
        phase_deg: wrap_degrees(fit.phase_rad.to_degrees()),
        phase_se_deg: fit.phase_se_rad.and_then(|p| finite(p.to_degrees())),
        offset_m: fit.offset,
        residual_rms_m: fit.residual_rms,
        cycles_used: (segment.end_s - segment.start_s) * frequency_hz,
        road_amplitude_m: ctx.road_amplitude_m,
        amplitude_ratio,
    };
    ForcedAnalysis {
        segment,
        spectrum,
        response: Some(response),
    }
}

/// `deg` wrapped into (−180, 180].
fn wrap_degrees(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_fit_reads_amplitude_phase_and_offset() {
        let f = 2.9;
        let phi = (-121.96f64).to_radians();
        let fit = fit_sine(
            300,
            |i| {
                let t = i as f64 / 60.0;
                (t, 0.4 + 0.007 * (std::f64::consts::TAU * f * t + phi).sin())
            },
            f,
        )
        .unwrap();
        assert!((fit.amplitude - 0.007).abs() < 1e-12);
        assert!((fit.phase_rad - phi).abs() < 1e-9);
        assert!((fit.offset - 0.4).abs() < 1e-12);
    }

    #[test]
    fn grid_wave_is_within_1e_13_of_sin_cos_on_and_off_the_grid() {
        let (t0, dt, n) = (0.25, 0.002, 5_001);
        let t: Vec<f64> = (0..n).map(|k| t0 + k as f64 * dt).collect();
        let tb = super::super::timebase::build_timebase(&t, &t).unwrap();
        let f = 2.9;
        let omega = std::f64::consts::TAU * f;
        let wave = GridWave::new(&tb, f);
        let mut worst: f64 = 0.0;
        for k in 0..n {
            // On the grid, slightly off it (series) and far off it (`sin_cos`).
            for t in [tb.time(k), tb.time(k) + 3e-7 * dt, tb.time(k) + 0.4 * dt] {
                let (s, c) = wave.at(k, t);
                let (s0, c0) = (omega * t).sin_cos();
                worst = worst.max((s - s0).abs()).max((c - c0).abs());
            }
            assert_eq!(wave.on_grid(k), wave.at(k, tb.time(k)));
        }
        assert!(worst < 1e-13, "{worst}");
        assert_eq!(wave.at(n, 30.0), (omega * 30.0).sin_cos());
    }

    #[test]
    fn degrees_wrap_into_minus_180_to_180() {
        assert_eq!(wrap_degrees(190.0), -170.0);
        assert_eq!(wrap_degrees(-190.0), 170.0);
        assert_eq!(wrap_degrees(180.0), 180.0);
    }
}
