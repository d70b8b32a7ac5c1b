//! Rendering samples: columnar JSON (`{"t": [...], "z_s": [...]}`, uPlot's data shape) or
//! CSV, streamed in chunks of [`crate::export::chunks::CHUNK_BYTES`] so the text of a large
//! answer is never held whole.
//!
//! An answer may be cut to a time window (`t_from`, `t_to` [s], both inclusive) and
//! decimated to at most `max_points` rows by min–max buckets ([`min_max_rows`]: every
//! channel keeps its minimum and maximum of each bucket, so no peak is lost). One answer
//! holds at most [`MAX_RESPONSE_VALUES`] values (rows × channels); more is refused with
//! `response_too_large`, naming the parameters that ask for less.

use super::error::{ApiError, ApiResult};
use crate::compare::decimate::min_max_rows;
use crate::export::{CsvChunks, CsvFormat, JsonChunks};
use crate::model::channels::Channel;
use crate::model::grid::TimeWindow;
use crate::model::series::RunSeries;
use crate::store::StoredRun;
use axum::body::Body;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use std::borrow::Cow;
use std::convert::Infallible;

/// Most values (rows × channels) one samples answer may hold: all of `t` and one
/// channel of a run of 2 M samples.
pub const MAX_RESPONSE_VALUES: usize = 4_000_000;
/// Fewest rows `max_points` may ask for.
pub const MIN_POINTS: usize = 10;

/// Output format of the samples route.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum SampleFormat {
    Json,
    Csv,
}

/// What part of the samples to send, and how.
#[derive(Debug, Clone, Copy)]
pub struct Selection {
    pub format: SampleFormat,
    pub csv: CsvFormat,
    /// Time window [s], inclusive.
    pub t_from: Option<f64>,
    pub t_to: Option<f64>,
    /// Most rows, by min–max decimation.
    pub max_points: Option<usize>,
}

impl Selection {
    /// Checks the window and the point count.
    ///
    /// # Errors
    /// `invalid_parameters` naming `t_from`, `t_to` or `max_points`.
    pub fn checked(self) -> ApiResult<Self> {
        for (name, v) in [("t_from", self.t_from), ("t_to", self.t_to)] {
            if v.is_some_and(|v| !v.is_finite()) {
                return Err(ApiError::bad_parameter(
                    name,
                    format!("{name} must be a finite time in seconds"),
                ));
            }
        }
        if let (Some(a), Some(b)) = (self.t_from, self.t_to)
            && a > b
        {
            return Err(ApiError::bad_parameter(
                "t_to",
                "t_to must not be before t_from",
            ));
        }
        if let Some(p) = self.max_points
            && !(MIN_POINTS..=MAX_RESPONSE_VALUES).contains(&p)
        {
            return Err(ApiError::bad_parameter(
                "max_points",
                format!("max_points must be {MIN_POINTS} to {MAX_RESPONSE_VALUES}"),
            ));
        }
        Ok(self)
    }

    /// The time window asked for, if any.
    #[must_use]
    pub fn window(&self) -> Option<TimeWindow> {
        (self.t_from.is_some() || self.t_to.is_some()).then_some(TimeWindow {
            from_s: self.t_from,
            to_s: self.t_to,
        })
    }

    /// Whether the whole run of `n` samples over `channels` columns is asked for and is
    /// more than one answer may hold (known before the samples are read).
    ///
    /// # Errors
    /// `response_too_large`.
    pub fn check_whole(&self, n: usize, channels: usize) -> ApiResult<()> {
        if self.t_from.is_none() && self.t_to.is_none() && self.max_points.is_none() {
            return too_large(n, channels);
        }
        Ok(())
    }
}

/// Refuses `rows × channels` values above [`MAX_RESPONSE_VALUES`].
fn too_large(rows: usize, channels: usize) -> ApiResult<()> {
    let values = rows.saturating_mul(channels);
    if values <= MAX_RESPONSE_VALUES {
        return Ok(());
    }
    let fit = (MAX_RESPONSE_VALUES / channels.max(1)).max(MIN_POINTS);
    Err(ApiError::new(
        StatusCode::UNPROCESSABLE_ENTITY,
        "response_too_large",
        "Response too large",
        format!(
            "the answer would hold {rows} rows of {channels} channels, more than the \
             {MAX_RESPONSE_VALUES} values one answer may hold; ask for max_points={fit} or \
             less, a time window with t_from and t_to, or fewer channels"
        ),
    )
    .with("parameter", "max_points")
    .with("max_values", MAX_RESPONSE_VALUES)
    .with("max_points", fit))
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

/// The selected rows of the channels, as owned columns.
///
/// # Errors
/// `response_too_large`.
fn select(
    series: &RunSeries,
    channels: &[Channel],
    selection: &Selection,
) -> ApiResult<Vec<(&'static str, Vec<f64>)>> {
    let columns: Vec<(Channel, Cow<'_, [f64]>)> = channels
        .iter()
        .filter_map(|c| series.channel(*c).map(|v| (*c, v)))
        .collect();
    let range = match selection.window() {
        // The caller reads `t` with the channels whenever a window is asked for (a
        // simulation's series holds the window's rows alone already).
        Some(window) => window.rows_of(&series.channel(Channel::T).unwrap_or_default()),
        None => 0..columns.first().map_or(0, |(_, v)| v.len()),
    };
    let signals: Vec<&[f64]> = columns
        .iter()
        .filter(|(c, _)| *c != Channel::T)
        .map(|(_, v)| v.as_ref())
        .collect();
    let rows = match selection.max_points {
        Some(p) if range.len() > p => {
            // Two rows per signal per bucket, and the window's last row.
            let buckets = (p - 1) / (2 * signals.len().max(1));
            Some(min_max_rows(&signals, range.clone(), buckets))
        }
        _ => None,
    };
    too_large(rows.as_ref().map_or(range.len(), Vec::len), columns.len())?;
    Ok(columns
        .iter()
        .map(|(c, v)| {
            let picked = match &rows {
                Some(rows) => rows.iter().map(|&k| v[k]).collect(),
                None => v[range.clone()].to_vec(),
            };
            (c.name(), picked)
        })
        .collect())
}

/// A body sent chunk by chunk as `chunks` writes it.
fn streamed(chunks: impl Iterator<Item = String> + Send + 'static) -> Body {
    Body::from_stream(futures_util::stream::iter(chunks.map(Ok::<_, Infallible>)))
}

/// Renders the selected rows of the channels of a run (those it lacks are left out).
///
/// # Errors
/// `response_too_large`.
pub fn render(
    run: &StoredRun,
    series: &RunSeries,
    channels: &[Channel],
    selection: &Selection,
) -> ApiResult<Response> {
    let columns = select(series, channels, selection)?;
    Ok(match selection.format {
        SampleFormat::Json => (
            [(
                header::CONTENT_TYPE,
                HeaderValue::from_static("application/json"),
            )],
            streamed(JsonChunks::new(columns)),
        )
            .into_response(),
        SampleFormat::Csv => super::csv::download(
            streamed(CsvChunks::new(columns, selection.csv)),
            &download_name(&run.meta.name, run.id.as_str(), "csv"),
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn too_large_names_the_parameter_and_a_point_count_that_fits() {
        assert!(too_large(2_000_000, 2).is_ok());
        let e = too_large(2_000_000, 5).unwrap_err();
        assert_eq!(e.code, "response_too_large");
        assert_eq!(e.status, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(e.extra["parameter"], "max_points");
        assert_eq!(e.extra["max_points"], 800_000);
    }
}
