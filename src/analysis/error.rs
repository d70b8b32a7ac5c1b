//! Why an analysis can refuse its input.
//!
//! Only input that cannot be analysed at all is an error. A valid but awkward signal (no
//! release, too few peaks, a fit that does not converge, …) still gives a
//! [`super::DisplacementAnalysis`], with the affected parts absent and a
//! [`super::Warning`] saying why.

/// An input that cannot be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// `t` and `z` differ in length.
    #[error("t has {t_len} samples but z has {z_len}")]
    LengthMismatch { t_len: usize, z_len: usize },
    /// Fewer samples than any of the estimators needs.
    #[error("need at least {min} samples, got {n}")]
    TooFewSamples { n: usize, min: usize },
    /// A time or displacement is NaN or infinite.
    #[error("{channel}[{index}] is not a finite number")]
    NonFinite { channel: &'static str, index: usize },
    /// A time or displacement is beyond ±1e9 (s or m): not a measurement.
    #[error("{channel}[{index}] exceeds 1e9 in magnitude")]
    TooLarge { channel: &'static str, index: usize },
    /// Time does not increase strictly from one sample to the next.
    #[error("time must increase: t[{index}] = {value_s} s is not after t[{}] = {previous_s} s", index - 1)]
    NonIncreasingTime {
        index: usize,
        previous_s: f64,
        value_s: f64,
    },
    /// Every displacement is the same (to rounding), so there is nothing to analyse.
    #[error("the displacement is constant")]
    ConstantSignal,
    /// A value in the [`super::AnalysisContext`] is out of range.
    #[error("{field} must be a finite number > 0, got {value}")]
    InvalidContext { field: &'static str, value: f64 },
}

impl AnalysisError {
    /// Stable machine-readable code, e.g. `"constant_signal"`.
    #[must_use]
    pub fn code(&self) -> &'static str {
        match self {
            Self::LengthMismatch { .. } => "length_mismatch",
            Self::TooFewSamples { .. } => "too_few_samples",
            Self::NonFinite { .. } => "non_finite",
            Self::TooLarge { .. } => "too_large",
            Self::NonIncreasingTime { .. } => "non_increasing_time",
            Self::ConstantSignal => "constant_signal",
            Self::InvalidContext { .. } => "invalid_context",
        }
    }
}
