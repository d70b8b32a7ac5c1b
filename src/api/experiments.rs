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
use super::extract::{Acting, AppPath, read_body};
use super::idempotency::{IdempotencyKey, KeyHeader};
use super::locale;
use super::located;
use crate::service::experiments::Upload;
use crate::store::RunId;
use crate::wire::experiment::{
    ExperimentMetadata, ExperimentResponse, PreviewResponse, metadata_from_fields,
};
use crate::wire::views::{OriginalView, RunView};
use axum::Json;
use axum::extract::{FromRequest, Multipart, RawQuery, Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};

/// Longest file name kept [characters].
pub const MAX_FILENAME_CHARS: usize = 255;
/// Room for the metadata and the multipart framing above the file-size limit [bytes].
pub const UPLOAD_OVERHEAD_BYTES: usize = 256 * 1024;

pub(super) fn essence(content_type: &str) -> String {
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
    } else if super::extract::is_body_timeout(e) {
        super::extract::body_timeout()
    } else {
        ApiError::new(
            StatusCode::BAD_REQUEST,
            "invalid_body",
            "Unreadable body",
            format!("the multipart body cannot be read: {}", e.body_text()),
        )
    }
}

/// The media type an upload is kept and served with: the one the client gave, unless it
/// gave none or only the generic `application/octet-stream`; then `text/csv` for a `.csv`
/// file name and `text/plain` otherwise, since the parser has read it as text.
fn media_type_of(sent: Option<&str>, filename: &str) -> String {
    match sent.map(str::trim) {
        Some(t) if !t.is_empty() && essence(t) != "application/octet-stream" => {
            t.chars().take(MAX_FILENAME_CHARS).collect()
        }
        _ if filename.to_ascii_lowercase().ends_with(".csv") => "text/csv".into(),
        _ => "text/plain".into(),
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
            (bytes, filename, media_type)
        }
        "text/csv" | "text/plain" => {
            let bytes = read_body(req, state).await?;
            (bytes, None, Some(content_type))
        }
        _ => {
            return Err(ApiError::unsupported_media_type(format!(
                "send the file as multipart/form-data (part `file`) or as a text/csv or text/plain body, not `{content_type}`"
            )));
        }
    };
    let metadata: ExperimentMetadata = metadata_from_fields(&fields)?;
    let csv = media_type
        .as_deref()
        .is_some_and(|t| essence(t) == "text/csv");
    let filename = clean_filename(
        metadata
            .filename
            .as_deref()
            .or(filename.as_deref())
            .unwrap_or(if csv { "upload.csv" } else { "upload.txt" }),
    );
    let media_type = media_type_of(media_type.as_deref(), &filename);
    let default_name = if stem(&filename).trim().is_empty() {
        "experiment"
    } else {
        stem(&filename)
    };
    let spec = metadata.validate(default_name)?;
    Ok(Upload {
        bytes: bytes.to_vec(),
        filename,
        media_type,
        spec,
    })
}

/// Uploads a Tracker export and stores it as an experiment run.
#[utoipa::path(post, path = "/experiments", tag = "experiments",
    params(
        ("name" = Option<String>, Query, description = "run name (raw uploads; also a form field)"),
        ("copy" = Option<bool>, Query, description = "store a new run even for bytes already stored"),
        ("units" = Option<String>, Query, description = "length unit of columns without one in their header: m, cm or mm (not stated: m, and a position column that does not fit the bench is refused)"),
        ("force" = Option<bool>, Query, description = "store even when a position column does not fit the bench in a unit nobody stated"),
        ("filename" = Option<String>, Query, description = "file name of a raw upload"),
        KeyHeader,
    ),
    request_body(content = ExperimentMetadata, description = "multipart/form-data with parts `file` and `metadata` (JSON) or plain fields of the metadata's names; or a text/csv or text/plain body with the metadata as query parameters (`tag=KEY:VALUE`, `sprung`, `unsprung`, `m_s` … flat)",
        content_type = "multipart/form-data"),
    responses(
        (status = 201, body = ExperimentResponse, description = "stored: the run with its channels, analysis and diagnostics"),
        (status = 200, body = ExperimentResponse, description = "these bytes were stored before: the existing run, `duplicate: true`"),
        (status = 400, description = "malformed metadata JSON or multipart body"),
        (status = 413, description = "over the size, row or column limit"),
        (status = 415, description = "not text (binary or compressed), or a wrong content type"),
        (status = 422, description = "a bad Tracker file (with `line`/`column`), bad metadata (with `pointer`), `implausible_units` (with `likely_unit`), or a malformed or reused `Idempotency-Key` (with `parameter`)")))]
pub async fn create_experiment(
    State(state): State<AppState>,
    Acting(actor): Acting,
    RawQuery(raw): RawQuery,
    IdempotencyKey(key): IdempotencyKey,
    req: Request,
) -> ApiResult<Response> {
    let upload = read_upload(&state, raw.as_deref(), req).await?;
    let (run, duplicate) = state.service.upload(&actor, upload, key).await?;
    let location = format!("/api/v1/runs/{}", run.id);
    let body = ExperimentResponse {
        run: RunView::of(&run, locale::current()),
        duplicate,
    };
    // A duplicate answers 200 with the run stored before.
    let status = if duplicate {
        StatusCode::OK
    } else {
        StatusCode::CREATED
    };
    Ok(located(status, &location, body))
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
    Acting(actor): Acting,
    RawQuery(raw): RawQuery,
    req: Request,
) -> ApiResult<Json<PreviewResponse>> {
    let upload = read_upload(&state, raw.as_deref(), req).await?;
    let preview = state.service.preview(&actor, upload).await?;
    let upload = &preview.upload;
    let file = OriginalView {
        filename: upload.filename.clone(),
        media_type: upload.media_type.clone(),
        size_bytes: upload.bytes.len() as i64,
        sha256: preview.prepared.sha256.clone(),
    };
    Ok(Json(PreviewResponse::new(
        &upload.spec,
        &file,
        &preview.prepared.parsed,
        preview.prepared.analysis.clone(),
        preview.duplicate_of.clone(),
    )))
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
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<Response> {
    let original = state
        .service
        .original(&actor, &RunId::from_client(&id))
        .await?;
    // Uploads stored before media types were inferred may say application/octet-stream.
    let media_type = HeaderValue::from_str(&media_type_of(
        Some(&original.media_type),
        &original.filename,
    ))
    .unwrap_or_else(|_| HeaderValue::from_static("text/plain"));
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
    fn a_missing_or_generic_media_type_is_inferred_from_the_file_name() {
        assert_eq!(media_type_of(None, "massa A.CSV"), "text/csv");
        assert_eq!(media_type_of(None, "run.txt"), "text/plain");
        assert_eq!(media_type_of(Some(""), "run"), "text/plain");
        assert_eq!(
            media_type_of(Some("application/octet-stream"), "a.csv"),
            "text/csv"
        );
        assert_eq!(
            media_type_of(Some("text/csv; charset=utf-8"), "a.txt"),
            "text/csv; charset=utf-8"
        );
        assert_eq!(
            media_type_of(Some("application/vnd.ms-excel"), "a.csv"),
            "application/vnd.ms-excel"
        );
    }

    #[test]
    fn a_non_ascii_file_name_survives_in_the_utf8_form() {
        let d = content_disposition("ação.csv");
        assert!(d.contains("filename=\"a__o.csv\""), "{d}");
        assert!(d.contains("filename*=UTF-8''a%C3%A7%C3%A3o.csv"), "{d}");
    }
}
