//! `POST /api/v1/sweeps` and `GET /api/v1/sweeps/{id}` (JSON or CSV, one row per point).

use super::AppState;
use super::error::ApiResult;
use super::extract::{Acting, AppJson, AppPath, AppQuery};
use super::idempotency::{IdempotencyKey, KeyHeader};
use super::locale;
use super::samples::{SampleFormat, download_name};
use super::simulations::{WaitQuery, created_or_accepted, parse_wait};
use crate::export::columns_csv;
use crate::service::Submit;
use crate::service::studies::sweep_table;
use crate::store::{JobId, JobKind};
use crate::wire::sweep::SweepRequest;
use crate::wire::views::{StudyPage, StudyView};
use axum::Json;
use axum::extract::{RawQuery, State};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

/// Queues a parameter sweep.
///
/// The result holds `points`, `vary`, `columns`, the scale `factors` (when scaled), the
/// stored `traces`, and the columnar `table` (`{"k_s": [...], "body_f_hz": [...]}`).
#[utoipa::path(post, path = "/sweeps", tag = "sweeps", params(WaitQuery, KeyHeader), request_body = SweepRequest,
    responses(
        (status = 201, body = StudyView, description = "finished within `wait`"),
        (status = 202, body = StudyView, description = "queued"),
        (status = 422, description = "invalid field, or a grid above the cap, with `pointer`"),
        (status = 429, description = "queue full")))]
pub async fn create_sweep(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppQuery(q): AppQuery<WaitQuery>,
    key: IdempotencyKey,
    AppJson(request): AppJson<SweepRequest>,
) -> ApiResult<Response> {
    let how = Submit {
        wait: parse_wait(q.wait)?,
        retry: key.retry("sweeps", &request),
    };
    let done = state.service.sweep(&actor, request, &how).await?;
    let view = StudyView::of(&done.value, locale::current());
    let location = view.links.get("self").cloned().unwrap_or_default();
    Ok(created_or_accepted(done.finished, &location, view))
}

/// Lists sweeps, newest first, without their tables (`GET /api/v1/sweeps/{id}` has them).
#[utoipa::path(get, path = "/sweeps", tag = "sweeps", params(super::studies::StudyListQuery),
    responses((status = 200, body = StudyPage), (status = 422, description = "bad query, with `parameter`")))]
pub async fn list_sweeps(
    State(state): State<AppState>,
    Acting(actor): Acting,
    RawQuery(raw): RawQuery,
) -> ApiResult<Json<StudyPage>> {
    Ok(Json(
        super::studies::list(&state, &actor, JobKind::Sweep, raw.as_deref()).await?,
    ))
}

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct SweepQuery {
    /// `json` (default): status, progress and result; `csv`: the table, one row per point.
    pub format: Option<SampleFormat>,
    /// CSV only: `point` (default) writes `1.5` with commas between cells; `comma` writes
    /// `1,5` with semicolons between cells, as spreadsheets set to Portuguese (Brazil)
    /// read it.
    pub decimal: Option<String>,
}

/// A sweep's status, progress and result, or its table as CSV.
#[utoipa::path(get, path = "/sweeps/{id}", tag = "sweeps",
    params(("id" = String, Path, description = "sweep id"), SweepQuery),
    responses((status = 200, body = StudyView, description = "JSON, or CSV with `format=csv`"),
        (status = 404, description = "no such sweep"),
        (status = 409, description = "CSV asked for before the sweep succeeded")))]
pub async fn get_sweep(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    AppQuery(q): AppQuery<SweepQuery>,
) -> ApiResult<Response> {
    let job = state
        .service
        .study(&actor, JobKind::Sweep, &JobId::from_client(&id))
        .await?;
    let csv = super::csv::decimal(q.decimal.as_deref())?;
    if q.format != Some(SampleFormat::Csv) {
        return Ok(Json(StudyView::of(&job, locale::current())).into_response());
    }
    let table = sweep_table(&job)?;
    let columns: Vec<(&str, &[f64])> = table
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    Ok(super::csv::download(
        columns_csv(&columns, csv),
        &download_name("sweep", job.id.as_str(), "csv"),
    ))
}
