//! `POST /api/v1/sweeps` and `GET /api/v1/sweeps/{id}` (JSON or CSV, one row per point).

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::extract::{AppJson, AppPath, AppQuery};
use super::samples::{SampleFormat, download_name};
use super::simulations::{WaitQuery, parse_wait};
use super::studies::{self, StudyView};
use crate::export::columns_csv;
use crate::model::sweep::SweepRequest;
use axum::Json;
use axum::extract::State;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use serde_json::Value;

/// Queues a parameter sweep.
///
/// The result holds `points`, `vary`, `columns`, the scale `factors` (when scaled), the
/// stored `traces`, and the columnar `table` (`{"k_s": [...], "body_f_hz": [...]}`).
#[utoipa::path(post, path = "/sweeps", tag = "sweeps", params(WaitQuery), request_body = SweepRequest,
    responses(
        (status = 201, body = StudyView, description = "finished within `wait`"),
        (status = 202, body = StudyView, description = "queued"),
        (status = 422, description = "invalid field, or a grid above the cap, with `pointer`"),
        (status = 429, description = "queue full")))]
pub async fn create_sweep(
    State(state): State<AppState>,
    AppQuery(q): AppQuery<WaitQuery>,
    AppJson(request): AppJson<SweepRequest>,
) -> ApiResult<Response> {
    let wait = parse_wait(q.wait)?;
    let spec_json = serde_json::to_string(&request).map_err(|_| ApiError::internal())?;
    request.validate(state.config.max_samples)?;
    studies::submit(&state, "sweep", &spec_json, wait).await
}

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct SweepQuery {
    /// `json` (default): status, progress and result; `csv`: the table, one row per point.
    pub format: Option<SampleFormat>,
}

/// A sweep's status, progress and result, or its table as CSV.
#[utoipa::path(get, path = "/sweeps/{id}", tag = "sweeps",
    params(("id" = String, Path, description = "sweep id"), SweepQuery),
    responses((status = 200, body = StudyView, description = "JSON, or CSV with `format=csv`"),
        (status = 404, description = "no such sweep"),
        (status = 409, description = "CSV asked for before the sweep succeeded")))]
pub async fn get_sweep(
    State(state): State<AppState>,
    AppPath(id): AppPath,
    AppQuery(q): AppQuery<SweepQuery>,
) -> ApiResult<Response> {
    let view = StudyView::from_row(studies::get(&state, "sweep", &id).await?)?;
    if q.format != Some(SampleFormat::Csv) {
        return Ok(Json(view).into_response());
    }
    let Some(result) = view.result.as_ref() else {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_ready",
            "No table yet",
            format!(
                "the sweep is {}; its table exists once it has succeeded",
                view.status
            ),
        ));
    };
    let table = table_of(result).ok_or_else(ApiError::internal)?;
    let columns: Vec<(&str, &[f64])> = table
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    let mut response = (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/csv; charset=utf-8"),
        )],
        columns_csv(&columns),
    )
        .into_response();
    let disposition = format!(
        "attachment; filename=\"{}\"",
        download_name("sweep", &view.id, "csv")
    );
    if let Ok(v) = HeaderValue::from_str(&disposition) {
        response
            .headers_mut()
            .insert(header::CONTENT_DISPOSITION, v);
    }
    Ok(response)
}

/// The stored table's columns in `columns` order (nulls, never stored, read as NaN and
/// written back empty).
fn table_of(result: &Value) -> Option<Vec<(String, Vec<f64>)>> {
    let names = result.get("columns")?.as_array()?;
    let table = result.get("table")?;
    names
        .iter()
        .map(|n| {
            let name = n.as_str()?;
            let values = table
                .get(name)?
                .as_array()?
                .iter()
                .map(|v| v.as_f64().unwrap_or(f64::NAN))
                .collect();
            Some((name.to_string(), values))
        })
        .collect()
}
