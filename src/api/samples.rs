//! Sample export: columnar JSON (`{"t": [...], "z_s": [...]}`, uPlot's data shape) or CSV.

use super::error::{ApiError, ApiResult};
use crate::export::{Column, columns_csv, columns_json};
use crate::model::channels::{Channel, SimulatedSeries};
use crate::model::excitation::Excitation;
use crate::model::grid::Grid;
use crate::model::nonlinear::integrated_road_velocity;
use crate::model::params::ParamsInput;
use crate::model::series::{MeasuredSeries, RunSeries};
use crate::store::Store;
use crate::store::runs::RunRow;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use std::borrow::Cow;

/// Output format of the samples route.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum SampleFormat {
    Json,
    Csv,
}

/// Parses `channels=t,z_s`; every name must be one of the run's `available` channels.
/// Empty means all of them.
///
/// # Errors
/// `invalid_parameters` naming the channel the run lacks.
pub fn parse_channels(list: Option<&str>, available: &[Channel]) -> ApiResult<Vec<Channel>> {
    let Some(list) = list.filter(|l| !l.trim().is_empty()) else {
        return Ok(available.to_vec());
    };
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let channel = Channel::parse(name)
            .filter(|c| available.contains(c))
            .ok_or_else(|| {
                let known: Vec<&str> = available.iter().map(|c| c.name()).collect();
                ApiError::bad_parameter(
                    "channels",
                    format!(
                        "unknown channel `{name}`; this run has: {}",
                        known.join(", ")
                    ),
                )
            })?;
        if !out.contains(&channel) {
            out.push(channel);
        }
    }
    Ok(out)
}

/// Loads from storage what `channels` need, as the run's kind of series.
///
/// # Errors
/// `not_ready` when the run has no samples yet; storage errors.
pub async fn load_series(
    store: &Store,
    run: &RunRow,
    channels: &[Channel],
) -> ApiResult<RunSeries> {
    if run.status != "succeeded" {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_ready",
            "No samples yet",
            format!(
                "the run is {}; samples exist once it has succeeded",
                run.status
            ),
        ));
    }
    let simulated = run.kind == "simulation";
    let needed = RunSeries::needed_for(simulated, channels);
    let mut stored = store.get_channels(run.seq, &needed).await?;
    if !simulated {
        return Ok(RunSeries::Measured(MeasuredSeries::from_stored(stored)));
    }
    let n = usize::try_from(run.n_samples.unwrap_or(0)).unwrap_or(0);
    let sample_rate_hz = run.sample_rate_hz.unwrap_or(1.0);
    let input = stored_params(run).ok_or_else(ApiError::internal)?;
    let params = input.validate("").map_err(|_| ApiError::internal())?;
    let terms = input.terms();
    let mut road_velocity = Vec::new();
    if needed.contains(&Channel::ZR.name()) {
        // The road is not stored: it is regenerated from the excitation.
        let excitation = run
            .excitation
            .as_deref()
            .and_then(|e| serde_json::from_str(e).ok())
            .and_then(|e| Excitation::from_json(e, "").ok())
            .ok_or_else(ApiError::internal)?;
        let grid = Grid {
            n_samples: n,
            sample_rate_hz,
        };
        // Sampling a road (an ISO profile over many samples) is CPU work: off the async
        // threads.
        let (z_r, velocity) = tokio::task::spawn_blocking(move || {
            let z_r = excitation.sample(&grid);
            (z_r, integrated_road_velocity(&excitation, &grid, &terms))
        })
        .await
        .map_err(|_| ApiError::internal())?;
        stored.insert(Channel::ZR.name().to_string(), z_r);
        road_velocity = velocity;
    }
    Ok(RunSeries::Simulated(
        SimulatedSeries::from_stored(stored, n, params, sample_rate_hz)
            .with_terms(terms)
            .with_road_velocity(road_velocity),
    ))
}

/// The parameters a run was simulated with, as stored.
#[must_use]
pub fn stored_params(run: &RunRow) -> Option<ParamsInput> {
    run.params
        .as_deref()
        .and_then(|p| serde_json::from_str(p).ok())
}

/// A file name safe in a Content-Disposition header.
#[must_use]
pub fn download_name(name: &str, id: &str, extension: &str) -> String {
    let stem: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(60)
        .collect();
    format!("{stem}-{}.{extension}", &id[..id.len().min(8)])
}

/// Renders the channels of a run (those it lacks are left out).
#[must_use]
pub fn render(
    run: &RunRow,
    series: &RunSeries,
    channels: &[Channel],
    format: SampleFormat,
) -> Response {
    let owned: Vec<(Channel, Cow<'_, [f64]>)> = channels
        .iter()
        .filter_map(|c| series.channel(*c).map(|v| (*c, v)))
        .collect();
    let columns: Vec<Column<'_>> = owned.iter().map(|(c, v)| (c.name(), v.as_ref())).collect();
    match format {
        SampleFormat::Json => (
            [(
                header::CONTENT_TYPE,
                HeaderValue::from_static("application/json"),
            )],
            columns_json(&columns),
        )
            .into_response(),
        SampleFormat::Csv => {
            let disposition = format!(
                "attachment; filename=\"{}\"",
                download_name(&run.name, &run.id, "csv")
            );
            let mut response = (
                [(
                    header::CONTENT_TYPE,
                    HeaderValue::from_static("text/csv; charset=utf-8"),
                )],
                columns_csv(&columns),
            )
                .into_response();
            if let Ok(v) = HeaderValue::from_str(&disposition) {
                response
                    .headers_mut()
                    .insert(header::CONTENT_DISPOSITION, v);
            }
            response
        }
    }
}
