//! Runs: fetch, list, delete, and their samples.

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::extract::{Acting, AppPath, AppQuery};
use super::locale;
use super::samples::{SampleFormat, Selection, render};
use crate::export::CsvFormat;
use crate::model::channels::Channel;
use crate::service::runs::pick_channels;
use crate::store::{RunFilter, RunId, RunKind, RunStatus};
use crate::wire::views::{RunPage, RunView, runs_csv};
use axum::Json;
use axum::extract::{RawQuery, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

/// Default and largest page size of the runs list.
pub const DEFAULT_LIMIT: i64 = 50;
pub const MAX_LIMIT: i64 = 500;
/// Default and largest number of rows of the runs list as CSV.
pub const CSV_LIMIT: i64 = 10_000;

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct SamplesQuery {
    /// Comma-separated channel names (default: all), e.g. `t,z_s`.
    pub channels: Option<String>,
    /// `json` (default) or `csv` (a download).
    pub format: Option<SampleFormat>,
    /// CSV only: `point` (default) writes `1.5` with commas between cells; `comma` writes
    /// `1,5` with semicolons between cells, as spreadsheets set to Portuguese (Brazil)
    /// read it.
    pub decimal: Option<String>,
    /// Start of the time window [s], inclusive (default: the first sample).
    pub t_from: Option<f64>,
    /// End of the time window [s], inclusive (default: the last sample); not before
    /// `t_from`.
    pub t_to: Option<f64>,
    /// Most rows: a longer window is decimated by min–max buckets, every channel keeping
    /// its minimum and maximum of each bucket (and the window's last row).
    #[param(minimum = 10, maximum = 4_000_000)]
    pub max_points: Option<usize>,
}

/// Query of the runs list (the `tag` parameter may repeat).
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct ListQuery {
    /// `simulation` or `experiment`.
    pub kind: Option<String>,
    /// Case-insensitive part of the name.
    pub name: Option<String>,
    /// `KEY:VALUE`; repeat for several tags (all must match).
    pub tag: Option<String>,
    /// Page size, 1–500 (default 50).
    #[param(minimum = 1, maximum = 500)]
    pub limit: Option<i64>,
    /// Opaque cursor from the previous page's `next_cursor`.
    pub cursor: Option<String>,
    /// `NAME:MIN:MAX` on a parameter (m_s, m_u, k_s, c_s, k_t, c_t); repeatable, bounds optional.
    pub param: Option<String>,
    /// `newest` (default) or `oldest` first.
    pub order: Option<String>,
    /// `json` (default) or `csv`: a download of the same runs, up to 10 000 rows (the
    /// default `limit` then), with the next page's address in a `Link` header.
    pub format: Option<String>,
    /// CSV only: `point` (default) writes `1.5` with commas between cells; `comma` writes
    /// `1,5` with semicolons between cells, as spreadsheets set to Portuguese (Brazil)
    /// read it.
    pub decimal: Option<String>,
}

/// Most `tag` (and most `param`) filters of one query: each is one more condition of the
/// database query.
pub const MAX_FILTERS: usize = 32;

fn too_many(parameter: &str) -> ApiError {
    ApiError::bad_parameter(
        parameter,
        format!("at most {MAX_FILTERS} `{parameter}` filters in one query"),
    )
}

/// Adds a `tag=KEY:VALUE` filter to `tags`.
pub(super) fn push_tag(tags: &mut Vec<(String, String)>, value: &str) -> ApiResult<()> {
    if tags.len() == MAX_FILTERS {
        return Err(too_many("tag"));
    }
    let (k, v) = value
        .split_once(':')
        .ok_or_else(|| ApiError::bad_parameter("tag", "tag must be KEY:VALUE, e.g. group:3"))?;
    tags.push((k.to_string(), v.to_string()));
    Ok(())
}

/// The runs list as asked for: which runs, and in which format.
#[derive(Debug)]
pub(super) struct ListRequest {
    pub(super) filter: RunFilter,
    format: SampleFormat,
    csv: CsvFormat,
}

pub(super) fn parse_list_query(raw: Option<&str>) -> ApiResult<ListRequest> {
    let mut filter = RunFilter::default();
    let mut format = SampleFormat::Json;
    let mut csv = CsvFormat::default();
    let mut limit = None;
    for (key, value) in form_urlencoded::parse(raw.unwrap_or("").as_bytes()) {
        let value = value.into_owned();
        match key.as_ref() {
            "kind" => {
                filter.kind = Some(RunKind::parse(&value).ok_or_else(|| {
                    ApiError::bad_parameter("kind", "kind must be `simulation` or `experiment`")
                })?);
            }
            "name" => filter.name = Some(value).filter(|v| !v.is_empty()),
            "tag" => push_tag(&mut filter.tags, &value)?,
            "limit" => limit = Some(value),
            "format" => {
                format = match value.as_str() {
                    "json" => SampleFormat::Json,
                    "csv" => SampleFormat::Csv,
                    _ => {
                        return Err(ApiError::bad_parameter(
                            "format",
                            "format must be `json` or `csv`",
                        ));
                    }
                };
            }
            "decimal" => csv = super::csv::decimal(Some(&value))?,
            "param" => {
                if filter.param_ranges.len() == MAX_FILTERS {
                    return Err(too_many("param"));
                }
                filter.param_ranges.push(parse_param_range(&value)?);
            }
            "order" => {
                filter.oldest_first = match value.as_str() {
                    "newest" => false,
                    "oldest" => true,
                    _ => {
                        return Err(ApiError::bad_parameter(
                            "order",
                            "order must be `newest` or `oldest`",
                        ));
                    }
                };
            }
            "cursor" => {
                filter.before_seq = Some(decode_cursor(&value).ok_or_else(|| {
                    ApiError::bad_parameter("cursor", "cursor is not one this server issued")
                })?);
            }
            other => {
                return Err(ApiError::bad_parameter(
                    other,
                    format!("unknown query parameter `{other}`"),
                ));
            }
        }
    }
    let (default, max) = match format {
        SampleFormat::Json => (DEFAULT_LIMIT, MAX_LIMIT),
        SampleFormat::Csv => (CSV_LIMIT, CSV_LIMIT),
    };
    filter.limit = match limit {
        None => default,
        Some(text) => text
            .parse::<i64>()
            .ok()
            .filter(|l| (1..=max).contains(l))
            .ok_or_else(|| ApiError::bad_parameter("limit", format!("limit must be 1 to {max}")))?,
    };
    Ok(ListRequest {
        filter,
        format,
        csv,
    })
}

/// Parameters a range filter may name.
const RANGE_PARAMETERS: [&str; 6] = ["m_s", "m_u", "k_s", "c_s", "k_t", "c_t"];

/// `NAME:MIN:MAX`, either bound may be empty: `k_s:100:300`, `c_s::10`.
fn parse_param_range(value: &str) -> ApiResult<(&'static str, Option<f64>, Option<f64>)> {
    let bad = || {
        ApiError::bad_parameter(
            "param",
            format!(
                "param must be NAME:MIN:MAX with NAME one of {} and finite bounds, e.g. k_s:100:300",
                RANGE_PARAMETERS.join(", ")
            ),
        )
    };
    let mut parts = value.split(':');
    let (Some(name), Some(lo), Some(hi), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Err(bad());
    };
    let name = RANGE_PARAMETERS
        .iter()
        .find(|p| **p == name)
        .ok_or_else(bad)?;
    let bound = |text: &str| -> ApiResult<Option<f64>> {
        if text.is_empty() {
            return Ok(None);
        }
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(Some)
            .ok_or_else(bad)
    };
    Ok((name, bound(lo)?, bound(hi)?))
}

/// The opaque cursor of a list's page that ends at `seq`.
pub(super) fn encode_cursor(seq: i64) -> String {
    format!("s{seq:x}")
}

/// The `seq` a cursor of [`encode_cursor`] stands for.
pub(super) fn decode_cursor(cursor: &str) -> Option<i64> {
    i64::from_str_radix(cursor.strip_prefix('s')?, 16)
        .ok()
        .filter(|s| *s > 0)
}

/// Lists runs, newest first, as JSON or as a CSV download.
#[utoipa::path(get, path = "/runs", tag = "runs", params(ListQuery),
    responses((status = 200, body = RunPage, description = "JSON, or CSV with `format=csv`: \
        id, name, kind, status, created_at, the six parameters, tags (`key=value;…`), and the \
        analysed `f_hz` and `zeta` of `z_s`"),
        (status = 422, description = "bad query")))]
pub async fn list_runs(
    State(state): State<AppState>,
    Acting(actor): Acting,
    RawQuery(raw): RawQuery,
) -> ApiResult<Response> {
    let ListRequest {
        filter,
        format,
        csv,
    } = parse_list_query(raw.as_deref())?;
    let runs = state.service.runs(&actor, &filter).await?;
    let next_cursor = (runs.len() as i64 == filter.limit)
        .then(|| runs.last().map(|r| encode_cursor(r.seq())))
        .flatten();
    if format == SampleFormat::Json {
        return Ok(Json(RunPage {
            runs: runs
                .iter()
                .map(|r| RunView::listed(r, locale::current()))
                .collect(),
            next_cursor,
        })
        .into_response());
    }
    let body = tokio::task::spawn_blocking(move || runs_csv(&runs, csv))
        .await
        .map_err(|_| ApiError::internal())?;
    let mut response = super::csv::download(body, "runs.csv");
    if let Some(cursor) = next_cursor {
        let mut next: Vec<(String, String)> =
            form_urlencoded::parse(raw.unwrap_or_default().as_bytes())
                .filter(|(k, _)| k != "cursor")
                .map(|(k, v)| (k.into_owned(), v.into_owned()))
                .collect();
        next.push(("cursor".into(), cursor));
        let query = form_urlencoded::Serializer::new(String::new())
            .extend_pairs(next)
            .finish();
        if let Ok(link) = HeaderValue::from_str(&format!("</api/v1/runs?{query}>; rel=\"next\"")) {
            response.headers_mut().insert(header::LINK, link);
        }
    }
    Ok(response)
}

/// One run with its parameters, channels and analysis.
#[utoipa::path(get, path = "/runs/{id}", tag = "runs",
    params(("id" = String, Path, description = "run id")),
    responses((status = 200, body = RunView), (status = 404, description = "no such run")))]
pub async fn get_run(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<Json<RunView>> {
    let run = state.service.run(&actor, &RunId::from_client(&id)).await?;
    Ok(Json(RunView::of(&run, locale::current())))
}

/// Deletes a run with its samples and job.
#[utoipa::path(delete, path = "/runs/{id}", tag = "runs",
    params(("id" = String, Path, description = "run id")),
    responses((status = 204, description = "deleted"), (status = 404, description = "no such run")))]
pub async fn delete_run(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<StatusCode> {
    state
        .service
        .delete_run(&actor, &RunId::from_client(&id))
        .await?;
    Ok(StatusCode::NO_CONTENT)
}

/// The run's samples as columnar JSON or CSV.
#[utoipa::path(get, path = "/runs/{id}/samples", tag = "runs",
    params(("id" = String, Path, description = "run id"), SamplesQuery),
    responses((status = 200, description = "columnar JSON `{\"t\": [...], ...}` or CSV, \
            streamed; at most 4 000 000 values (rows × channels)"),
        (status = 404, description = "no such run"), (status = 409, description = "not finished"),
        (status = 422, description = "a channel the run lacks, a bad window or `max_points`, \
            or more values than one answer may hold (`response_too_large`)")))]
pub async fn get_samples(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    AppQuery(q): AppQuery<SamplesQuery>,
) -> ApiResult<Response> {
    let selection = Selection {
        format: q.format.unwrap_or(SampleFormat::Json),
        csv: super::csv::decimal(q.decimal.as_deref())?,
        t_from: q.t_from,
        t_to: q.t_to,
        max_points: q.max_points,
    }
    .checked()?;
    let run = state.service.run(&actor, &RunId::from_client(&id)).await?;
    let channels = pick_channels(&run, q.channels.as_deref())?;
    // Refused before the samples are read when the whole run is asked for (a run not yet
    // finished is `not_ready` first).
    if run.status == RunStatus::Succeeded {
        selection.check_whole(run.n_samples(), channels.len())?;
    }
    // A time window is found on `t`, asked for or not; a simulation's rows outside it
    // are not read.
    let mut reading = channels.clone();
    if selection.window().is_some() && !reading.contains(&Channel::T) {
        reading.push(Channel::T);
    }
    let series = state
        .service
        .series(&run, &reading, selection.window())
        .await?;
    tokio::task::spawn_blocking(move || render(&run, &series, &channels, &selection))
        .await
        .map_err(|_| ApiError::internal())?
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cursor_round_trips_and_rejects_garbage() {
        assert_eq!(decode_cursor(&encode_cursor(12345)), Some(12345));
        assert_eq!(decode_cursor("12345"), None);
        assert_eq!(decode_cursor("szz"), None);
    }

    #[test]
    fn repeated_tags_all_apply() {
        let f = parse_list_query(Some("tag=group:3&tag=load_kg:2&limit=10"))
            .unwrap()
            .filter;
        assert_eq!(f.tags.len(), 2);
        assert_eq!(f.limit, 10);
    }

    #[test]
    fn parameter_ranges_take_open_bounds_and_refuse_unknown_names() {
        let f = parse_list_query(Some("param=k_s:100:300&param=c_s::10&order=oldest"))
            .unwrap()
            .filter;
        assert_eq!(
            f.param_ranges,
            vec![("k_s", Some(100.0), Some(300.0)), ("c_s", None, Some(10.0))]
        );
        assert!(f.oldest_first);
        for bad in [
            "param=mass:1:2",
            "param=k_s:1",
            "param=k_s:a:2",
            "param=k_s:1:inf",
            "order=random",
        ] {
            assert!(parse_list_query(Some(bad)).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_csv_list_has_its_own_page_size() {
        let r = parse_list_query(Some("limit=5000&format=csv")).unwrap();
        assert_eq!((r.filter.limit, r.format), (5000, SampleFormat::Csv));
        assert_eq!(
            parse_list_query(Some("format=csv")).unwrap().filter.limit,
            CSV_LIMIT
        );
        let e = parse_list_query(Some("limit=5000")).unwrap_err();
        assert_eq!(e.extra["parameter"], "limit");
        let e = parse_list_query(Some("format=xml")).unwrap_err();
        assert_eq!(e.extra["parameter"], "format");
    }

    #[test]
    fn the_csv_list_takes_a_decimal_comma() {
        let r = parse_list_query(Some("format=csv&decimal=comma")).unwrap();
        assert_eq!(r.csv, CsvFormat::DecimalComma);
        let r = parse_list_query(Some("format=csv")).unwrap();
        assert_eq!(r.csv, CsvFormat::DecimalPoint);
        let e = parse_list_query(Some("format=csv&decimal=foo")).unwrap_err();
        assert_eq!(e.extra["parameter"], "decimal");
    }

    #[test]
    fn a_tag_without_colon_is_rejected() {
        let e = parse_list_query(Some("tag=group")).unwrap_err();
        assert_eq!(e.extra["parameter"], "tag");
    }
}
