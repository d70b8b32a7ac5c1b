//! The one-sided amplitude spectrum of one channel of a run, computed on read from the
//! stored samples, on a blocking thread.
//!
//! The convention is `analysis::spectrum`'s: Hann window, zero-padding, amplitudes in the
//! channel's unit (a sine of amplitude A reads A), about the mean of the whole record,
//! with the dominant peak interpolated between bins.

use super::{Actor, Service, ServiceError, blocking, runs::pick_channel};
use crate::analysis::{Spectrum, amplitude_spectrum};
use crate::model::channels::Channel;
use crate::store::RunId;

/// Largest number of spectrum points one request may ask for.
pub const MAX_SPECTRUM_POINTS: usize = 65_536;

impl Service {
    /// The spectrum of `channel` (default `z_s`) of a run, on `points` points.
    ///
    /// # Errors
    /// `not_found`, `not_ready`, a bad `channel` or `points`, or `no_spectrum` for a signal
    /// without one.
    pub async fn spectrum(
        &self,
        actor: &Actor,
        id: &RunId,
        channel: Option<&str>,
        points: usize,
    ) -> Result<(Channel, Spectrum), ServiceError> {
        let run = self.run(actor, id).await?;
        let channel = pick_channel(&run, channel)?;
        if !(2..=MAX_SPECTRUM_POINTS).contains(&points) {
            return Err(ServiceError::parameter(
                "points",
                format!("points must be 2 to {MAX_SPECTRUM_POINTS}"),
            ));
        }
        let series = self.series(&run, &[Channel::T, channel], None).await?;
        let spectrum = blocking(move || {
            let t = series.channel(Channel::T).unwrap_or_default();
            let z = series.channel(channel).unwrap_or_default();
            amplitude_spectrum(&t, &z, points)
        })
        .await?
        .map_err(|e| ServiceError::NoSpectrum {
            channel: channel.name(),
            detail: e.to_string(),
            code: e.code(),
        })?;
        Ok((channel, spectrum))
    }
}
