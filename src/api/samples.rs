//! Sample export: columnar JSON (`{"t": [...], "z_s": [...]}`, uPlot's data shape) or CSV.

use super::error::{ApiError, ApiResult};
use crate::export::{Column, columns_csv, columns_json};
use crate::model::channels::{Channel, SimulatedSeries};
use crate::model::params::ParamsInput;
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

/// Parses `channels=t,z_s`; every name must be a channel of the run. Empty means all.
///
/// # Errors
/// `invalid_parameters` naming the unknown channel.
pub fn parse_channels(list: Option<&str>) -> ApiResult<Vec<Channel>> {
    let Some(list) = list.filter(|l| !l.trim().is_empty()) else {
        return Ok(Channel::ALL.to_vec());
    };
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let channel = Channel::parse(name).ok_or_else(|| {
            let known: Vec<&str> = Channel::ALL.iter().map(|c| c.name()).collect();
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

/// Loads what `channels` need from storage and computes them.
///
/// # Errors
/// `not_ready` when the run has no samples yet; storage errors.
pub async fn load_channels(
    store: &Store,
    run: &RunRow,
    channels: &[Channel],
) -> ApiResult<(SimulatedSeries, Vec<Channel>)> {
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
    let mut needed: Vec<&str> = channels
        .iter()
        .flat_map(|c| c.dependencies())
        .map(|c| c.name())
        .collect();
    needed.sort_unstable();
    needed.dedup();
    let stored = store.get_channels(run.seq, &needed).await?;
    let params: ParamsInput = run
        .params
        .as_deref()
        .and_then(|p| serde_json::from_str(p).ok())
        .ok_or_else(ApiError::internal)?;
    let params = params.validate("").map_err(|_| ApiError::internal())?;
    let n = usize::try_from(run.n_samples.unwrap_or(0)).unwrap_or(0);
    let series = SimulatedSeries::from_stored(stored, n, params, run.sample_rate_hz.unwrap_or(1.0));
    Ok((series, channels.to_vec()))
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

/// Renders the channels of a simulated run.
#[must_use]
pub fn render(
    run: &RunRow,
    series: &SimulatedSeries,
    channels: &[Channel],
    format: SampleFormat,
) -> Response {
    let owned: Vec<(Channel, Cow<'_, [f64]>)> =
        channels.iter().map(|c| (*c, series.channel(*c))).collect();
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
