//! The sample grid of a run: `n_samples` instants `t_k = k / sample_rate_hz` [s],
//! `k = 0..n_samples`, starting at t = 0. Excitations are sampled on it and every output
//! channel has one value per grid instant.

/// What an excitation needs to know about the run it drives.
#[derive(Debug, Clone, Copy)]
pub struct Grid {
    /// Number of samples, t_k = k / sample_rate_hz for k = 0..n.
    pub n_samples: usize,
    /// Sample rate [Hz].
    pub sample_rate_hz: f64,
}

impl Grid {
    /// Duration from the first to the last sample [s].
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        (self.n_samples.saturating_sub(1)) as f64 / self.sample_rate_hz
    }

    /// Half the sample rate [Hz].
    pub(super) fn nyquist_hz(&self) -> f64 {
        self.sample_rate_hz / 2.0
    }
}
