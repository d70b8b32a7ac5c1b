//! Signal analysis of one displacement channel (pure: no I/O, no clock, deterministic).
//!
//! Input: times `t` (s), strictly increasing, possibly jittered or irregular, and
//! displacements `z` (m), absolute heights (Tracker) or deviations (simulations); the
//! sign does not matter, but positive up is the project's convention. All outputs are SI
//! with the unit in the field name (`frequency_hz`, `amplitude_m`, `start_s`). Every number
//! is finite; what cannot be estimated is `None` (JSON `null`) and a [`Warning`] says why.
//!
//! [`analyse_displacement`] runs, in order:
//!
//! 1. the time base ([`timebase`]): uniform, regularised (Tracker's 1 ms rounding) or
//!    resampled;
//! 2. the marking-noise σ from fourth differences (`stats`);
//! 3. for a **free** test ([`free`]): rest value and release ([`segment`]), the Hann
//!    spectrum of the decay ([`spectrum`]), the log decrement ([`free_decay`]), the
//!    spectral peak and half-power damping ([`half_power`]), the damped-sine fit
//!    ([`damped_sine_fit`]), their agreement, the viscous/Coulomb verdict ([`friction`]);
//! 4. for a **forced** test ([`forced`]): steady segment, excitation frequency, amplitude,
//!    phase and amplitude ratio;
//! 5. peak-to-peak, RMS, overshoot and settling ([`summary`]).
//!
//! [`amplitude_spectrum`] serves a spectrum on its own (about the mean of the record), and
//! [`analyse_run`] analyses the displacement channels of a stored run ([`run`]). Both read
//! a measured channel with gaps (NaN where Tracker had no mark) on its longest gap-free
//! stretch ([`gaps`]); [`analyse_displacement`] itself refuses a non-finite value.
//!
//! Parameter identification of the model from a track is [`identify`] (with the request
//! and its validation in [`fit_request`]).

pub mod damped_sine_fit;
pub mod error;
pub mod experiment;
pub mod forced;
pub mod free;
pub mod free_decay;
pub mod friction;
pub mod gaps;
pub mod half_power;
pub mod identify;
mod lsq;
mod peaks;
pub mod run;
pub mod segment;
mod spectral_peak;
pub mod spectrum;
pub(crate) mod stats;
pub mod summary;
pub mod timebase;
pub mod track_fit;

use crate::model::params::Params;
use serde::Serialize;

pub use error::AnalysisError;
pub use forced::ForcedResponse;
pub use free::FreeVibration;
pub use run::{
    ANALYSIS_BUFFERS, AnalysedRecord, ChannelAnalysis, PROFILE_TEST, RunAnalysis, analyse_run,
    analysed_record,
};
pub use segment::Segment;
pub use spectrum::{Spectrum, amplitude_spectrum, unpadded_fft_peak};
pub use summary::Summary;
pub use timebase::Timing;

/// Default points of a spectrum served on its own.
pub const DEFAULT_MAX_SPECTRUM_POINTS: usize = 4096;

/// The kind of test the record comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum TestKind {
    /// Released from a displacement and left to decay.
    Free,
    /// Driven by a cam or a harmonic road input.
    Forced,
}

/// What is known about the run besides the track.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AnalysisContext {
    pub test: TestKind,
    /// Excitation frequency of a forced test (Hz) (e.g. cam rpm/60 × lobes).
    pub excitation_frequency_hz: Option<f64>,
    /// Road (cam) input amplitude of a forced test (m).
    pub road_amplitude_m: Option<f64>,
    /// Bench parameters, for the friction force of a Coulomb decay.
    pub params: Option<Params>,
}

impl AnalysisContext {
    /// A free test with nothing else known.
    #[must_use]
    pub fn free() -> Self {
        Self {
            test: TestKind::Free,
            excitation_frequency_hz: None,
            road_amplitude_m: None,
            params: None,
        }
    }

    /// A forced test with nothing else known.
    #[must_use]
    pub fn forced() -> Self {
        Self {
            test: TestKind::Forced,
            ..Self::free()
        }
    }

    fn validate(&self) -> Result<(), AnalysisError> {
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(AnalysisError::InvalidContext { field, value })
            }
        };
        if let Some(f) = self.excitation_frequency_hz {
            positive("excitation_frequency_hz", f)?;
        }
        if let Some(a) = self.road_amplitude_m {
            positive("road_amplitude_m", a)?;
        }
        if let Some(p) = self.params {
            positive("params.m_s", p.m_s)?;
            positive("params.m_u", p.m_u)?;
            positive("params.k_s", p.k_s)?;
            positive("params.k_t", p.k_t)?;
            if !(p.c_s.is_finite() && p.c_s >= 0.0) {
                return Err(AnalysisError::InvalidContext {
                    field: "params.c_s",
                    value: p.c_s,
                });
            }
        }
        Ok(())
    }
}

/// Something the analysis could not do, or a caveat on what it did.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Warning {
    /// Stable identifier, e.g. `too_few_peaks`.
    pub code: &'static str,
    /// For people.
    pub message: String,
}

impl Warning {
    fn new(code: &'static str, message: impl Into<String>) -> Self {
        Self {
            code,
            message: message.into(),
        }
    }
}

/// The analysis of one displacement channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DisplacementAnalysis {
    pub test: TestKind,
    /// Input samples.
    pub n_samples: usize,
    /// Sample rate of the uniform grid (Hz).
    pub sample_rate_hz: f64,
    pub timing: Timing,
    /// Estimated white marking noise σ (m).
    pub noise_rms_m: f64,
    /// Where the track settles (free: median of the last 20 %) or its steady mean (forced:
    /// the sine fit's offset, else the segment mean) (m).
    pub rest_value_m: f64,
    pub segment: Segment,
    /// Spectrum of the segment, about the rest value (free) or the mean (forced): its
    /// peaks and how it was made, no points, so that the analysis stored with every run
    /// stays small (the spectrum route serves the points).
    pub spectrum: Spectrum,
    pub summary: Summary,
    pub free: Option<FreeVibration>,
    pub forced: Option<ForcedResponse>,
    /// Missing samples and the stretch analysed, when the channel had gaps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gaps: Option<gaps::Gaps>,
    pub warnings: Vec<Warning>,
}

/// Analyses the displacement channel (t (s), z (m)) of a run described by `ctx`.
///
/// # Errors
///
/// [`AnalysisError`] for input that cannot be analysed: unequal lengths, fewer than
/// [`timebase::MIN_SAMPLES`] samples, non-finite or absurd values, non-increasing time, a
/// constant signal, or an out-of-range context value.
pub fn analyse_displacement(
    t: &[f64],
    z: &[f64],
    ctx: &AnalysisContext,
) -> Result<DisplacementAnalysis, AnalysisError> {
    ctx.validate()?;
    let tb = timebase::build_timebase(t, z)?;
    let noise = stats::noise_sigma(&tb.z);
    let mut warnings = Vec::new();
    match tb.timing.kind {
        timebase::TimingKind::Uniform => {}
        timebase::TimingKind::Regularised => warnings.push(Warning::new(
            "times_regularised",
            format!(
                "sample times deviate up to {:.2e} s from a uniform grid (e.g. rounded to 1 ms); \
                 the fitted uniform grid is used",
                tb.timing.max_deviation_s
            ),
        )),
        timebase::TimingKind::Resampled => warnings.push(Warning::new(
            "times_resampled",
            format!(
                "sample times are irregular (up to {:.2e} s off a uniform grid); z was linearly \
                 interpolated onto a uniform grid for the spectrum, peaks and summary",
                tb.timing.max_deviation_s
            ),
        )),
    }
    let (rest_value_m, segment, spectrum, summary, free, forced) = match ctx.test {
        TestKind::Free => {
            let a = free::analyse_free(&tb, noise, ctx, &mut warnings);
            (
                a.rest_value,
                a.segment,
                a.spectrum.peak_reading(),
                a.summary,
                Some(a.free),
                None,
            )
        }
        TestKind::Forced => {
            let a = forced::analyse_forced(&tb, noise, ctx, &mut warnings);
            let steady = &tb.z[tb.z.len() - a.spectrum.grid.n_samples..];
            let level = a.response.map_or_else(
                || steady.iter().sum::<f64>() / steady.len() as f64,
                |r| r.offset_m,
            );
            (
                level,
                a.segment,
                a.spectrum,
                summary::summarise(steady, level),
                None,
                a.response,
            )
        }
    };
    let segment_z = &tb.z[tb.z.len() - spectrum.grid.n_samples..];
    Ok(DisplacementAnalysis {
        test: ctx.test,
        n_samples: t.len(),
        sample_rate_hz: tb.sample_rate_hz(),
        timing: tb.timing,
        noise_rms_m: noise,
        rest_value_m,
        segment,
        spectrum: spectrum.document(segment_z, tb.timing, (Vec::new(), Vec::new())),
        summary,
        free,
        forced,
        gaps: None,
        warnings,
    })
}

/// `Some(x)` if x is finite.
fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}
