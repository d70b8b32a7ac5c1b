//! The class view of a course: `GET /api/v1/courses/{id}/summary` (JSON, or CSV with
//! `format=csv`), `GET /api/v1/courses/{id}/export.csv` and `export.json` (one row per
//! run), the CSV in either format of `decimal`, and the class plots
//! `GET /api/v1/courses/{id}/plots/{frequency|damping|overlay}.{svg|png}`. Each covers the
//! runs the caller may read (see [`crate::service::class`]).

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::extract::{Acting, AppPath};
use super::plots::respond;
use crate::class::course_csv;
use crate::export::CsvFormat;
use crate::plot::class::{damping_figure, frequency_figure};
use crate::service::class::summary_table;
use crate::service::plots::{Encoding, plot_size};
use crate::store::CourseId;
use crate::wire::class::{ClassSummaryView, course_records};
use axum::Json;
use axum::extract::{Path, RawQuery, State};
use axum::response::{IntoResponse, Response};

/// The query parameters `format` (`json` or `csv`) and `decimal` of a route answering
/// JSON or CSV: the CSV format when CSV is asked for.
pub(super) fn csv_query(raw: Option<&str>) -> ApiResult<Option<CsvFormat>> {
    let (mut csv, mut decimal) = (false, CsvFormat::default());
    for (key, value) in form_urlencoded::parse(raw.unwrap_or("").as_bytes()) {
        match (key.as_ref(), value.as_ref()) {
            ("format", "json") => csv = false,
            ("format", "csv") => csv = true,
            ("format", _) => {
                return Err(ApiError::bad_parameter(
                    "format",
                    "format must be `json` or `csv`",
                ));
            }
            ("decimal", value) => decimal = super::csv::decimal(Some(value))?,
            (other, _) => {
                return Err(ApiError::bad_parameter(
                    "query",
                    format!("unknown parameter `{other}`; this route takes format, decimal"),
                ));
            }
        }
    }
    Ok(csv.then_some(decimal))
}

/// The one query parameter `decimal` of a route answering CSV only.
pub(super) fn decimal_query(raw: Option<&str>) -> ApiResult<CsvFormat> {
    let mut decimal = CsvFormat::default();
    for (key, value) in form_urlencoded::parse(raw.unwrap_or("").as_bytes()) {
        match key.as_ref() {
            "decimal" => decimal = super::csv::decimal(Some(&value))?,
            other => {
                return Err(ApiError::bad_parameter(
                    "query",
                    format!("unknown parameter `{other}`; this route takes decimal"),
                ));
            }
        }
    }
    Ok(decimal)
}

/// One row per team and condition: runs, measured frequency and damping (mean ± SD, 95 %
/// interval), the model's values, the difference, fitted values and flags.
#[utoipa::path(get, path = "/courses/{id}/summary", tag = "class",
    params(("id" = String, Path, description = "course id"),
        ("format" = Option<String>, Query, description = "`json` (default) or `csv`"),
        ("decimal" = Option<String>, Query, description = super::csv::DECIMAL_DESCRIPTION)),
    responses((status = 200, body = ClassSummaryView), (status = 404, description = "not a course of the caller"),
        (status = 422, description = "a bad `format` or `decimal`, with `parameter`")))]
pub async fn get_summary(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    RawQuery(raw): RawQuery,
) -> ApiResult<Response> {
    let csv = csv_query(raw.as_deref())?;
    let summary = state
        .service
        .course_summary(&actor, &CourseId::from_client(&id))
        .await?;
    Ok(match csv {
        Some(format) => super::csv::download(summary_table(&summary, format), "class-summary.csv"),
        None => Json(ClassSummaryView::from(&summary)).into_response(),
    })
}

/// The course's runs as a tidy table: one row per run with team, author, kind, condition,
/// parameters and analysed quantities (text cells defused for spreadsheets).
#[utoipa::path(get, path = "/courses/{id}/export.csv", tag = "class",
    params(("id" = String, Path, description = "course id"),
        ("decimal" = Option<String>, Query, description = super::csv::DECIMAL_DESCRIPTION)),
    responses((status = 200, content_type = "text/csv", description = "one row per run"),
        (status = 404, description = "not a course of the caller"),
        (status = 422, description = "a bad `decimal`, with `parameter`")))]
pub async fn get_export(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    RawQuery(raw): RawQuery,
) -> ApiResult<Response> {
    let format = decimal_query(raw.as_deref())?;
    let runs = state
        .service
        .course_class_runs(&actor, &CourseId::from_client(&id))
        .await?;
    Ok(super::csv::download(
        course_csv(&runs, format),
        "course-runs.csv",
    ))
}

/// The course's runs as JSON records: the columns of `export.csv`, one object per run.
#[utoipa::path(get, path = "/courses/{id}/export.json", tag = "class",
    params(("id" = String, Path, description = "course id")),
    responses((status = 200, description = "one object per run"),
        (status = 404, description = "not a course of the caller")))]
pub async fn get_export_json(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<Json<Vec<serde_json::Map<String, serde_json::Value>>>> {
    let runs = state
        .service
        .course_class_runs(&actor, &CourseId::from_client(&id))
        .await?;
    Ok(Json(course_records(&runs)))
}

/// A class plot: `frequency` (measured against model natural frequency per team and
/// spring, 95 % intervals, the 1:1 line), `damping` (damping ratio per team) or `overlay`
/// (every team's mean free-vibration track, aligned at release); `.svg` or `.png`.
#[utoipa::path(get, path = "/courses/{id}/plots/{plot}", tag = "class",
    params(("id" = String, Path, description = "course id"),
        ("plot" = String, Path, description = "frequency.svg, frequency.png, damping.svg, damping.png, overlay.svg or overlay.png")),
    responses((status = 200, description = "the plot"), (status = 404, description = "no such plot or course")))]
pub async fn get_plot(
    State(state): State<AppState>,
    Acting(actor): Acting,
    Path((id, plot)): Path<(String, String)>,
) -> ApiResult<Response> {
    let (name, encoding) = match plot.rsplit_once('.') {
        Some((name, "svg")) => (name, Encoding::Svg),
        Some((name, "png")) => (name, Encoding::Png),
        _ => return Err(ApiError::not_found("plot")),
    };
    if !["frequency", "damping", "overlay"].contains(&name) {
        return Err(ApiError::not_found("plot"));
    }
    let size = plot_size(None, None)?;
    let course = CourseId::from_client(&id);
    let figure = match name {
        "overlay" => {
            let read = state.service.course_runs(&actor, &course).await?;
            state
                .service
                .class_overlay(&actor, &read.runs, &read.labels, size)
                .await?
        }
        _ => {
            let summary = state.service.course_summary(&actor, &course).await?;
            if name == "frequency" {
                frequency_figure(&summary, size)
            } else {
                damping_figure(&summary, size)
            }
        }
    };
    respond(figure, encoding).await
}
