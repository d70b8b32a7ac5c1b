//! `GET /api/v1/runs/{id}/spectrum`: the one-sided amplitude spectrum of one channel,
//! computed on read from the stored samples, on a blocking thread.
//!
//! The convention is `analysis::spectrum`'s: Hann window, zero-padding, amplitudes in the
//! channel's unit (a sine of amplitude A reads A), about the mean of the whole record,
//! with the dominant peak interpolated between bins.

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::extract::{AppPath, AppQuery};
use super::runs::not_found;
use super::samples::load_series;
use super::views::run_channels;
use crate::analysis::{DEFAULT_MAX_SPECTRUM_POINTS, Spectrum, amplitude_spectrum};
use crate::model::channels::Channel;
use axum::Json;
use axum::extract::State;
use serde::{Deserialize, Serialize};

/// Most points a client may ask for.
pub const MAX_SPECTRUM_POINTS: usize = 65_536;

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct SpectrumQuery {
    /// Channel to transform (default `z_s`); any channel of the run but `t`.
    pub channel: Option<String>,
    /// Most points served (2–65536, default 4096); the largest bin of each run of bins is kept.
    pub points: Option<usize>,
}

/// The spectrum of one channel of a run.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct SpectrumView {
    pub channel: &'static str,
    /// SI unit of the amplitudes.
    pub unit: &'static str,
    /// `frequencies_hz`, `amplitudes_m`, `window`, `n_samples`, `n_fft`, `peak`, ….
    #[serde(flatten)]
    #[schema(value_type = Object)]
    pub spectrum: Spectrum,
}

/// The amplitude spectrum of a channel.
#[utoipa::path(get, path = "/runs/{id}/spectrum", tag = "runs",
    params(("id" = String, Path, description = "run id"), SpectrumQuery),
    responses((status = 200, body = SpectrumView),
        (status = 404, description = "no such run"), (status = 409, description = "not finished"),
        (status = 422, description = "a channel the run lacks, or a signal without a spectrum")))]
pub async fn get_spectrum(
    State(state): State<AppState>,
    AppPath(id): AppPath,
    AppQuery(q): AppQuery<SpectrumQuery>,
) -> ApiResult<Json<SpectrumView>> {
    let run = state.store.get_run(&id).await.map_err(not_found("run"))?;
    let available = run_channels(&run);
    let name = q.channel.as_deref().unwrap_or("z_s");
    let channel = Channel::parse(name)
        .filter(|c| *c != Channel::T && available.contains(c))
        .ok_or_else(|| {
            let known: Vec<&str> = available
                .iter()
                .filter(|c| **c != Channel::T)
                .map(|c| c.name())
                .collect();
            ApiError::bad_parameter(
                "channel",
                format!(
                    "this run has no channel `{name}`; it has: {}",
                    known.join(", ")
                ),
            )
        })?;
    let points = q.points.unwrap_or(DEFAULT_MAX_SPECTRUM_POINTS);
    if !(2..=MAX_SPECTRUM_POINTS).contains(&points) {
        return Err(ApiError::bad_parameter(
            "points",
            format!("points must be 2 to {MAX_SPECTRUM_POINTS}"),
        ));
    }
    let series = load_series(&state.store, &run, &[Channel::T, channel]).await?;
    let spectrum = tokio::task::spawn_blocking(move || {
        let t = series.channel(Channel::T).unwrap_or_default();
        let z = series.channel(channel).unwrap_or_default();
        amplitude_spectrum(&t, &z, points)
    })
    .await
    .map_err(|_| ApiError::internal())?
    .map_err(|e| {
        ApiError::new(
            axum::http::StatusCode::UNPROCESSABLE_ENTITY,
            "no_spectrum",
            "No spectrum",
            format!("channel {}: {e}", channel.name()),
        )
        .with("analysis_code", e.code())
    })?;
    Ok(Json(SpectrumView {
        channel: channel.name(),
        unit: channel.unit(),
        spectrum,
    }))
}
