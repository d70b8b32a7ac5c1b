//! `POST /api/v1/experiments` (+ `/preview`) and `GET /api/v1/runs/{id}/original`.
//!
//! An upload arrives as `multipart/form-data` (part `file`, part `metadata` as JSON or
//! plain form fields) or as a raw `text/csv` / `text/plain` body with the metadata in the
//! query; both paths read the same bytes with the same metadata into the same run.
//! Parsing, hashing and analysis run on a blocking thread; the run, its channels, tags,
//! original bytes, metadata, diagnostics and analysis are stored in one transaction.
//! The same bytes uploaded again answer `200` with the existing run (`duplicate: true`)
//! unless `copy` is asked for.

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::experiment_meta::{ExperimentMetadata, ExperimentSpec, metadata_from_fields};
use super::extract::{AppPath, read_body};
use super::runs::not_found;
use super::views::RunView;
use crate::analysis::analyse_run;
use crate::ingest::{ColumnInfo, IngestError, Limits, ParsedTrack, parse_tracker};
use crate::store::experiments::{NewExperiment, Original, Stored};
use axum::Json;
use axum::body::Bytes;
use axum::extract::{FromRequest, Multipart, RawQuery, Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde_json::Value;
use sha2::{Digest, Sha256};

/// Rows of each column shown by the preview.
pub const PREVIEW_ROWS: usize = 20;
/// Longest file name kept [characters].
pub const MAX_FILENAME_CHARS: usize = 255;
/// Room for the metadata and the multipart framing above the file-size limit [bytes].
pub const UPLOAD_OVERHEAD_BYTES: usize = 256 * 1024;

/// A stored (or found) experiment.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ExperimentResponse {
    #[serde(flatten)]
    pub run: RunView,
    /// Whether the same bytes were stored before and this is that run.
    pub duplicate: bool,
}

/// One column of the file as the preview shows it.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct PreviewColumn {
    pub track: String,
    pub name: String,
    /// SI unit after conversion, or the header's unit.
    pub unit: Option<String>,
    /// The first rows (`null` where the cell was empty).
    pub head: Vec<Option<f64>>,
}

/// What an upload would store.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct PreviewResponse {
    pub name: String,
    pub tags: std::collections::BTreeMap<String, String>,
    pub notes: Option<String>,
    #[schema(value_type = Object)]
    pub metadata: Value,
    #[schema(value_type = Option<Object>)]
    pub params: Option<Value>,
    pub filename: String,
    pub media_type: String,
    pub size_bytes: usize,
    pub sha256: String,
    /// The run already holding these bytes, if any.
    pub duplicate_of: Option<String>,
    /// Channels the run would have: `t`, `z_s` and, with a wheel track, `z_u`.
    pub channels: Vec<&'static str>,
    pub n_samples: usize,
    /// The first rows of `t`, `z_s` and `z_u` [s, m].
    #[schema(value_type = Object)]
    pub head: Value,
    /// Every column of every track, with its first rows.
    pub columns: Vec<PreviewColumn>,
    #[schema(value_type = Object)]
    pub diagnostics: Value,
    #[schema(value_type = Object)]
    pub analysis: Value,
}

/// An upload as received: the file and what the client said about it.
struct Upload {
    bytes: Bytes,
    filename: String,
    media_type: String,
    spec: ExperimentSpec,
}

/// An upload parsed, hashed and analysed.
struct Prepared {
    sha256: String,
    parsed: ParsedTrack,
    analysis: Value,
}

fn essence(content_type: &str) -> String {
    content_type
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase()
}

fn query_pairs(raw: Option<&str>) -> Vec<(String, String)> {
    form_urlencoded::parse(raw.unwrap_or("").as_bytes())
        .map(|(k, v)| (k.into_owned(), v.into_owned()))
        .collect()
}

fn multipart_error(e: &axum::extract::multipart::MultipartError) -> ApiError {
    if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
        ApiError::payload_too_large("the upload is larger than the server accepts")
    } else {
        ApiError::new(
            StatusCode::BAD_REQUEST,
            "invalid_body",
            "Unreadable body",
            format!("the multipart body cannot be read: {}", e.body_text()),
        )
    }
}

/// The last path component, at most [`MAX_FILENAME_CHARS`] characters.
fn clean_filename(name: &str) -> String {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name).trim();
    base.chars().take(MAX_FILENAME_CHARS).collect()
}

fn stem(filename: &str) -> &str {
    match filename.rsplit_once('.') {
        Some((stem, _)) if !stem.is_empty() => stem,
        _ => filename,
    }
}

/// Reads either kind of upload and validates its metadata.
async fn read_upload(state: &AppState, raw_query: Option<&str>, req: Request) -> ApiResult<Upload> {
    let content_type = req
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string();
    let mut fields = query_pairs(raw_query);
    let (bytes, filename, media_type) = match essence(&content_type).as_str() {
        "multipart/form-data" => {
            let mut multipart = Multipart::from_request(req, state).await.map_err(|e| {
                ApiError::new(e.status(), "invalid_body", "Unreadable body", e.body_text())
            })?;
            let mut file = None;
            while let Some(field) = multipart
                .next_field()
                .await
                .map_err(|e| multipart_error(&e))?
            {
                let name = field.name().unwrap_or("").to_string();
                if name == "file" {
                    let filename = field.file_name().map(str::to_string);
                    let media_type = field.content_type().map(str::to_string);
                    let bytes = field.bytes().await.map_err(|e| multipart_error(&e))?;
                    file = Some((bytes, filename, media_type));
                } else {
                    let text = field.text().await.map_err(|e| multipart_error(&e))?;
                    fields.push((name, text));
                }
            }
            let (bytes, filename, media_type) = file.ok_or_else(|| {
                ApiError::bad_parameter("file", "the multipart body has no `file` part")
            })?;
            (
                bytes,
                filename,
                media_type.unwrap_or_else(|| "application/octet-stream".into()),
            )
        }
        "text/csv" | "text/plain" => {
            let bytes = read_body(req, state).await?;
            (bytes, None, content_type)
        }
        _ => {
            return Err(ApiError::unsupported_media_type(format!(
                "send the file as multipart/form-data (part `file`) or as a text/csv or text/plain body, not `{content_type}`"
            )));
        }
    };
    let metadata: ExperimentMetadata = metadata_from_fields(&fields)?;
    let filename = clean_filename(
        metadata
            .filename
            .as_deref()
            .or(filename.as_deref())
            .unwrap_or(if essence(&media_type) == "text/csv" {
                "upload.csv"
            } else {
                "upload.txt"
            }),
    );
    let default_name = if stem(&filename).trim().is_empty() {
        "experiment"
    } else {
        stem(&filename)
    };
    let spec = metadata.validate(default_name)?;
    Ok(Upload {
        bytes,
        filename,
        media_type: media_type.chars().take(MAX_FILENAME_CHARS).collect(),
        spec,
    })
}

/// Parses, hashes and analyses on a blocking thread.
async fn prepare(upload: &Upload, limits: Limits) -> ApiResult<Prepared> {
    let bytes = upload.bytes.clone();
    let options = upload.spec.parse_options(limits);
    let ctx = upload.spec.analysis_context();
    let prepared = tokio::task::spawn_blocking(move || -> Result<Prepared, IngestError> {
        let parsed = parse_tracker(&bytes, &options)?;
        let analysis = analyse_run(&parsed.t, &parsed.z_s, parsed.z_u.as_deref(), &ctx);
        Ok(Prepared {
            sha256: hex(&Sha256::digest(&bytes)),
            analysis: serde_json::to_value(analysis).unwrap_or(Value::Null),
            parsed,
        })
    })
    .await
    .map_err(|e| {
        tracing::error!(error = %e, "the upload's parser thread failed");
        ApiError::internal()
    })?;
    Ok(prepared?)
}

fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::with_capacity(64), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

fn limits(state: &AppState) -> Limits {
    Limits {
        max_bytes: state.config.max_upload_bytes,
        max_rows: state.config.max_upload_rows,
        ..Limits::default()
    }
}

/// Mean frame rate of the stored times [Hz]: (n − 1) / (t_last − t_first), which is the
/// rate the parser rebuilt Tracker's 1 ms-rounded times at, or the given `fps`.
fn sample_rate_hz(t: &[f64]) -> Option<f64> {
    let span = t.last()? - t.first()?;
    Some((t.len() - 1) as f64 / span).filter(|f| f.is_finite() && *f > 0.0)
}

fn to_json<T: Serialize>(value: &T) -> ApiResult<String> {
    serde_json::to_string(value).map_err(|e| {
        tracing::error!(error = %e, "cannot serialise an upload document");
        ApiError::internal()
    })
}

async fn respond(state: &AppState, stored: Stored) -> ApiResult<Response> {
    let (status, run_id, duplicate) = match stored {
        Stored::Created { run_id } => (StatusCode::CREATED, run_id, false),
        Stored::Duplicate { run_id } => (StatusCode::OK, run_id, true),
    };
    let run = RunView::from_row(state.store.get_run(&run_id).await?)?;
    let mut response = (status, Json(ExperimentResponse { run, duplicate })).into_response();
    if let Ok(location) = HeaderValue::from_str(&format!("/api/v1/runs/{run_id}")) {
        response.headers_mut().insert(header::LOCATION, location);
    }
    Ok(response)
}

/// Uploads a Tracker export and stores it as an experiment run.
#[utoipa::path(post, path = "/experiments", tag = "experiments",
    params(
        ("name" = Option<String>, Query, description = "run name (raw uploads; also a form field)"),
        ("copy" = Option<bool>, Query, description = "store a new run even for bytes already stored"),
        ("filename" = Option<String>, Query, description = "file name of a raw upload"),
    ),
    request_body(content = ExperimentMetadata, description = "multipart/form-data with parts `file` and `metadata` (JSON) or plain fields of the metadata's names; or a text/csv or text/plain body with the metadata as query parameters (`tag=KEY:VALUE`, `sprung`, `unsprung`, `m_s` … flat)",
        content_type = "multipart/form-data"),
    responses(
        (status = 201, body = ExperimentResponse, description = "stored: the run with its channels, analysis and diagnostics"),
        (status = 200, body = ExperimentResponse, description = "these bytes were stored before: the existing run, `duplicate: true`"),
        (status = 400, description = "malformed metadata JSON or multipart body"),
        (status = 413, description = "over the size, row or column limit"),
        (status = 415, description = "not text (binary or compressed), or a wrong content type"),
        (status = 422, description = "a bad Tracker file (with `line`/`column`) or bad metadata (with `pointer`)")))]
pub async fn create_experiment(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
    req: Request,
) -> ApiResult<Response> {
    let upload = read_upload(&state, raw.as_deref(), req).await?;
    let prepared = prepare(&upload, limits(&state)).await?;
    let Prepared {
        sha256,
        parsed,
        analysis,
    } = prepared;
    let spec = &upload.spec;
    let new = NewExperiment {
        name: spec.meta.name.clone(),
        tags: spec.meta.tags.clone(),
        notes: spec.meta.notes.clone(),
        params_json: spec
            .params
            .map(|p| to_json(&crate::model::params::ParamsInput::from(p)))
            .transpose()?,
        metadata_json: to_json(&spec.stored_metadata())?,
        diagnostics_json: to_json(&parsed.diagnostics)?,
        analysis_json: to_json(&analysis)?,
        sample_rate_hz: sample_rate_hz(&parsed.t),
        t: parsed.t,
        z_s: parsed.z_s,
        z_u: parsed.z_u,
        original: Original {
            filename: upload.filename.clone(),
            media_type: upload.media_type.clone(),
            sha256,
            bytes: upload.bytes.to_vec(),
        },
    };
    let stored = state.store.insert_experiment(&new, spec.copy).await?;
    respond(&state, stored).await
}

fn head_of(values: &[f64]) -> &[f64] {
    &values[..values.len().min(PREVIEW_ROWS)]
}

fn preview_column(c: &ColumnInfo) -> PreviewColumn {
    PreviewColumn {
        track: c.track.clone(),
        name: c.name.clone(),
        unit: c.unit.clone(),
        head: c.values.iter().take(PREVIEW_ROWS).copied().collect(),
    }
}

/// Parses and analyses an upload without storing anything.
#[utoipa::path(post, path = "/experiments/preview", tag = "experiments",
    request_body(content = ExperimentMetadata, description = "the same bodies as POST /experiments",
        content_type = "multipart/form-data"),
    responses(
        (status = 200, body = PreviewResponse, description = "what the upload would store"),
        (status = 413, description = "over a limit"), (status = 415, description = "not text"),
        (status = 422, description = "a bad Tracker file or bad metadata")))]
pub async fn preview_experiment(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
    req: Request,
) -> ApiResult<Json<PreviewResponse>> {
    let upload = read_upload(&state, raw.as_deref(), req).await?;
    let prepared = prepare(&upload, limits(&state)).await?;
    let duplicate_of = state
        .store
        .find_experiment_by_sha256(&prepared.sha256)
        .await?;
    let parsed = &prepared.parsed;
    let spec = &upload.spec;
    let mut head = serde_json::Map::new();
    head.insert("t".into(), serde_json::json!(head_of(&parsed.t)));
    head.insert("z_s".into(), serde_json::json!(head_of(&parsed.z_s)));
    let mut channels = vec!["t", "z_s"];
    if let Some(z_u) = &parsed.z_u {
        head.insert("z_u".into(), serde_json::json!(head_of(z_u)));
        channels.push("z_u");
    }
    Ok(Json(PreviewResponse {
        name: spec.meta.name.clone(),
        tags: spec.meta.tags.clone(),
        notes: spec.meta.notes.clone(),
        metadata: spec.stored_metadata(),
        params: spec
            .params
            .map(|p| serde_json::to_value(crate::model::params::ParamsInput::from(p)))
            .transpose()
            .map_err(|_| ApiError::internal())?,
        filename: upload.filename.clone(),
        media_type: upload.media_type.clone(),
        size_bytes: upload.bytes.len(),
        sha256: prepared.sha256.clone(),
        duplicate_of,
        channels,
        n_samples: parsed.t.len(),
        head: Value::Object(head),
        columns: parsed.columns.iter().map(preview_column).collect(),
        diagnostics: serde_json::to_value(&parsed.diagnostics).map_err(|_| ApiError::internal())?,
        analysis: prepared.analysis,
    }))
}

/// `filename="ascii"; filename*=UTF-8''percent-encoded` (RFC 6266).
fn content_disposition(filename: &str) -> String {
    let ascii: String = filename
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_. ()".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let encoded: String = filename
        .bytes()
        .map(|b| {
            if b.is_ascii_alphanumeric() || b"-_.".contains(&b) {
                char::from(b).to_string()
            } else {
                format!("%{b:02X}")
            }
        })
        .collect();
    format!("attachment; filename=\"{ascii}\"; filename*=UTF-8''{encoded}")
}

/// The file an experiment was made from, byte for byte.
#[utoipa::path(get, path = "/runs/{id}/original", tag = "runs",
    params(("id" = String, Path, description = "run id")),
    responses((status = 200, description = "the uploaded bytes, with their file name and media type; ETag is their SHA-256"),
        (status = 404, description = "no such run, or not an experiment")))]
pub async fn get_original(
    State(state): State<AppState>,
    AppPath(id): AppPath,
) -> ApiResult<Response> {
    let original = state
        .store
        .get_original(&id)
        .await
        .map_err(not_found("experiment"))?;
    let media_type = HeaderValue::from_str(&original.media_type)
        .unwrap_or_else(|_| HeaderValue::from_static("application/octet-stream"));
    let mut response = (StatusCode::OK, original.bytes).into_response();
    let headers = response.headers_mut();
    headers.insert(header::CONTENT_TYPE, media_type);
    // A download, never rendered: the media type is the client's word.
    headers.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    headers.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static("sandbox"),
    );
    if let Ok(v) = HeaderValue::from_str(&content_disposition(&original.filename)) {
        headers.insert(header::CONTENT_DISPOSITION, v);
    }
    if let Ok(v) = HeaderValue::from_str(&format!("\"{}\"", original.sha256)) {
        headers.insert(header::ETAG, v);
    }
    Ok(response)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_windows_path_keeps_only_the_file_name() {
        assert_eq!(clean_filename(r"C:\Users\ana\massa A.txt"), "massa A.txt");
        assert_eq!(stem("massa A.txt"), "massa A");
    }

    #[test]
    fn a_non_ascii_file_name_survives_in_the_utf8_form() {
        let d = content_disposition("ação.csv");
        assert!(d.contains("filename=\"a__o.csv\""), "{d}");
        assert!(d.contains("filename*=UTF-8''a%C3%A7%C3%A3o.csv"), "{d}");
    }
}
