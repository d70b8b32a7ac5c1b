//! `GET /api/v1/runs/{id}/spectrum`: the one-sided amplitude spectrum of one channel,
//! computed on read from the stored samples, on a blocking thread.
//!
//! The convention is `analysis::spectrum`'s: Hann window, zero-padding, amplitudes in the
//! channel's unit (a sine of amplitude A reads A), about the mean of the whole record,
//! with the dominant peak interpolated between bins.

use super::AppState;
use super::error::ApiResult;
use super::extract::{Acting, AppPath, AppQuery};
use crate::analysis::{DEFAULT_MAX_SPECTRUM_POINTS, Spectrum};
use crate::store::RunId;
use axum::Json;
use axum::extract::State;
use serde::{Deserialize, Serialize};

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct SpectrumQuery {
    /// Channel to transform (default `z_s`); any channel of the run but `t`.
    pub channel: Option<String>,
    /// Most points served (2–65536, default 4096); the largest bin of each run of bins is kept.
    #[param(minimum = 2, maximum = 65536)]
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
    Acting(actor): Acting,
    AppPath(id): AppPath,
    AppQuery(q): AppQuery<SpectrumQuery>,
) -> ApiResult<Json<SpectrumView>> {
    let (channel, spectrum) = state
        .service
        .spectrum(
            &actor,
            &RunId::from_client(&id),
            q.channel.as_deref(),
            q.points.unwrap_or(DEFAULT_MAX_SPECTRUM_POINTS),
        )
        .await?;
    Ok(Json(SpectrumView {
        channel: channel.name(),
        unit: channel.unit(),
        spectrum,
    }))
}
