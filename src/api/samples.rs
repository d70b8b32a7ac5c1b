//! Rendering samples: columnar JSON (`{"t": [...], "z_s": [...]}`, uPlot's data shape) or CSV.

use crate::export::{Column, CsvFormat, columns_csv, columns_json};
use crate::model::channels::Channel;
use crate::model::series::RunSeries;
use crate::store::StoredRun;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use std::borrow::Cow;

/// Output format of the samples route.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum SampleFormat {
    Json,
    Csv,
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

/// Renders the channels of a run (those it lacks are left out); CSV in `csv`.
#[must_use]
pub fn render(
    run: &StoredRun,
    series: &RunSeries,
    channels: &[Channel],
    format: SampleFormat,
    csv: CsvFormat,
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
        SampleFormat::Csv => super::csv::download(
            columns_csv(&columns, csv),
            &download_name(&run.meta.name, run.id.as_str(), "csv"),
        ),
    }
}
