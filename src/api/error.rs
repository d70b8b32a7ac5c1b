//! Every error the API returns, rendered as `application/problem+json` (RFC 9457).
//!
//! Each problem has a stable machine `code` (its `type` is `/docs/problems#CODE`), a
//! `title`, the HTTP `status`, a `detail` for humans, and where it applies the `pointer`
//! (JSON pointer of the field at fault), the query `parameter`, or the `line`/`column`.
//! Server faults are logged with their cause and answered with a generic 500.
//!
//! The code and the title are the same in every language. The `detail` and the `detail`
//! of each entry of `errors` are written in the request's language ([`super::locale`])
//! when the catalogue of [`crate::i18n`] translates all of them, and in English
//! otherwise; `Content-Language` says which, and `Vary: Accept-Language` that it depends
//! on the request.

use crate::i18n::{Language, translate};
use crate::ingest::{IngestError, IngestErrorKind};
use crate::model::validation::{FieldError, ValidationError, at_pointer, summary};
use crate::service::ServiceError;
use crate::store::StoreError;
use crate::wire::{JsonError, WireError};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde_json::{Map, Value, json};

/// An API error: status, stable code and the problem document's members.
#[derive(Debug, Clone)]
pub struct ApiError {
    pub status: StatusCode,
    pub code: &'static str,
    pub title: &'static str,
    /// In English.
    pub detail: String,
    /// The fields at fault (`errors`), each with its pointer and English message; when
    /// there are some, `detail` is their [`summary`].
    pub errors: Box<[FieldError]>,
    /// Extension members: `pointer`, `parameter`, `line`, `column`, …
    pub extra: Map<String, Value>,
    pub retry_after_s: Option<u64>,
}

impl ApiError {
    #[must_use]
    pub fn new(
        status: StatusCode,
        code: &'static str,
        title: &'static str,
        detail: impl Into<String>,
    ) -> Self {
        Self {
            status,
            code,
            title,
            detail: detail.into(),
            errors: Box::default(),
            extra: Map::new(),
            retry_after_s: None,
        }
    }

    /// Adds an extension member.
    #[must_use]
    pub fn with(mut self, key: &str, value: impl Into<Value>) -> Self {
        self.extra.insert(key.to_string(), value.into());
        self
    }

    #[must_use]
    pub fn not_found(what: &str) -> Self {
        Self::new(
            StatusCode::NOT_FOUND,
            "not_found",
            "Not found",
            format!("no {what} with that id"),
        )
    }

    /// A bad query parameter.
    #[must_use]
    pub fn bad_parameter(parameter: &str, detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid_parameters",
            "Invalid parameters",
            detail,
        )
        .with("parameter", parameter)
    }

    /// A known caller without the right (`403 forbidden`).
    #[must_use]
    pub fn forbidden(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::FORBIDDEN, "forbidden", "Forbidden", detail)
    }

    /// No usable credential (`401 unauthenticated`, with `WWW-Authenticate: Bearer`).
    #[must_use]
    pub fn unauthenticated(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::UNAUTHORIZED,
            "unauthenticated",
            "Unauthenticated",
            detail,
        )
    }

    #[must_use]
    pub fn internal() -> Self {
        Self::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "Internal error",
            "the server failed to handle the request; it has been logged",
        )
    }

    /// `status storage_full` with a `Retry-After` of a minute: the disk is full.
    #[must_use]
    pub fn storage_full(status: StatusCode, detail: &'static str) -> Self {
        let mut err = Self::new(status, "storage_full", "Storage full", detail);
        err.retry_after_s = Some(60);
        err
    }

    #[must_use]
    pub fn payload_too_large(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "payload_too_large",
            "Payload too large",
            detail,
        )
    }

    #[must_use]
    pub fn unsupported_media_type(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported_media_type",
            "Unsupported media type",
            detail,
        )
    }
}

impl From<ValidationError> for ApiError {
    fn from(e: ValidationError) -> Self {
        let mut err = Self::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid_parameters",
            "Invalid parameters",
            e.to_string(),
        )
        .with("pointer", e.pointer());
        err.errors = e.errors.into_boxed_slice();
        err
    }
}

impl From<IngestError> for ApiError {
    /// The parser's own code and status (415 not text, 413 over a limit, 422 otherwise),
    /// with `line` and `column` (1-based, in the decoded text) where they apply.
    fn from(e: IngestError) -> Self {
        let (status, title) = match e.kind() {
            IngestErrorKind::NotText => (StatusCode::UNSUPPORTED_MEDIA_TYPE, "Not a text file"),
            IngestErrorKind::OverLimit => (StatusCode::PAYLOAD_TOO_LARGE, "Upload over a limit"),
            IngestErrorKind::Unreadable => {
                (StatusCode::UNPROCESSABLE_ENTITY, "Unreadable Tracker file")
            }
        };
        let mut err = Self::new(status, e.code(), title, e.to_string());
        if let Some(line) = e.line() {
            err = err.with("line", line);
        }
        if let Some(column) = e.column() {
            err = err.with("column", column);
        }
        err
    }
}

impl From<JsonError> for ApiError {
    fn from(e: JsonError) -> Self {
        match e {
            JsonError::Syntax {
                message,
                line,
                column,
            } => Self::new(
                StatusCode::BAD_REQUEST,
                "invalid_json",
                "Malformed JSON",
                format!("the body is not valid JSON: {message}"),
            )
            .with("line", line)
            .with("column", column),
            JsonError::Data { pointer, message } => {
                let mut err = Self::new(
                    StatusCode::UNPROCESSABLE_ENTITY,
                    "invalid_parameters",
                    "Invalid parameters",
                    at_pointer(&pointer, &message),
                )
                .with("pointer", pointer.clone());
                err.errors = Box::new([FieldError::new(pointer, message)]);
                err
            }
        }
    }
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::NotFound => Self::not_found("resource"),
            StoreError::QueueFull { capacity } => {
                let mut err = Self::new(
                    StatusCode::TOO_MANY_REQUESTS,
                    "queue_full",
                    "Job queue full",
                    format!("{capacity} jobs are already waiting; retry shortly"),
                );
                err.retry_after_s = Some(1);
                err
            }
            StoreError::KeyReused => Self::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "idempotency_key_reused",
                "Idempotency key reused",
                "this Idempotency-Key came before with another request; a new request needs a new key",
            )
            .with("parameter", "Idempotency-Key"),
            StoreError::Busy => {
                let mut err = Self::new(
                    StatusCode::SERVICE_UNAVAILABLE,
                    "unavailable",
                    "Database busy",
                    "the database stayed locked; retry shortly",
                );
                err.retry_after_s = Some(1);
                err
            }
            StoreError::Unavailable => {
                tracing::error!("the database cannot be reached");
                let mut err = Self::new(
                    StatusCode::SERVICE_UNAVAILABLE,
                    "unavailable",
                    "Database unavailable",
                    "the database cannot be reached: nothing was stored; retry shortly",
                );
                err.retry_after_s = Some(5);
                err
            }
            StoreError::Unconfirmed => {
                tracing::error!("the database went away while a request was being committed");
                let mut err = Self::new(
                    StatusCode::SERVICE_UNAVAILABLE,
                    "unavailable",
                    "Database unavailable",
                    "the database went away while the request was being committed, so it may have been stored; repeat the request with the same Idempotency-Key to learn whether",
                );
                err.retry_after_s = Some(5);
                err
            }
            StoreError::Full => {
                tracing::error!("storage full: a write was refused");
                Self::storage_full(
                    StatusCode::INSUFFICIENT_STORAGE,
                    "the server's disk is full: nothing was stored; retry once space is freed",
                )
            }
            other => {
                tracing::error!(error = %other, "storage failure");
                Self::internal()
            }
        }
    }
}

impl From<WireError> for ApiError {
    fn from(e: WireError) -> Self {
        match e {
            WireError::Json(e) => e.into(),
            WireError::Invalid(e) => e.into(),
            WireError::Parameter { parameter, detail } => Self::bad_parameter(parameter, detail),
        }
    }
}

impl From<ServiceError> for ApiError {
    fn from(e: ServiceError) -> Self {
        let detail = e.to_string();
        let conflict = |code, title| Self::new(StatusCode::CONFLICT, code, title, detail.clone());
        match e {
            ServiceError::NotFound { what, id } => {
                let err = Self::not_found(what);
                match id {
                    Some(id) => err.with("run", id),
                    None => err,
                }
            }
            ServiceError::Invalid(e) => e.into(),
            ServiceError::BadParameter {
                parameter,
                detail,
                run,
            } => {
                let err = Self::bad_parameter(parameter, detail);
                match run {
                    Some(run) => err.with("run", run),
                    None => err,
                }
            }
            ServiceError::NotReady { .. } => conflict("not_ready", "No samples yet"),
            ServiceError::NoTable { .. } => conflict("not_ready", "No table yet"),
            ServiceError::JobFinished { .. } => conflict("job_finished", "Job already finished"),
            ServiceError::NoOverlap(detail) => Self::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "no_overlap",
                "Runs do not overlap",
                detail,
            ),
            ServiceError::NoSpectrum { code, .. } => Self::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "no_spectrum",
                "No spectrum",
                detail,
            )
            .with("analysis_code", code),
            ServiceError::Ingest(e) => e.into(),
            ServiceError::ImplausibleUnits(columns) => {
                let first = &columns[0];
                Self::new(
                    StatusCode::UNPROCESSABLE_ENTITY,
                    "implausible_units",
                    "Implausible length unit",
                    detail,
                )
                .with("parameter", "units")
                .with("track", first.track.clone())
                .with("likely_unit", first.likely_unit.map(|u| u.symbol()))
                .with(
                    "implausible",
                    serde_json::to_value(&columns).unwrap_or_default(),
                )
            }
            ServiceError::Roster(e) => Self::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid_roster",
                "Invalid roster",
                detail,
            )
            .with("line", e.line),
            ServiceError::Forbidden(detail) => Self::forbidden(detail),
            ServiceError::BadCredentials => Self::new(
                StatusCode::UNAUTHORIZED,
                "invalid_credentials",
                "Invalid credentials",
                detail,
            ),
            ServiceError::Store(e) => e.into(),
            ServiceError::Internal(reason) => {
                tracing::error!(%reason, "internal failure");
                Self::internal()
            }
        }
    }
}

impl ApiError {
    /// The detail and the messages of `errors` in `language`, when the catalogue has all
    /// of them.
    fn texts_in(&self, language: Language) -> Option<(String, Vec<String>)> {
        let messages = self
            .errors
            .iter()
            .map(|f| translate(&f.message, language))
            .collect::<Option<Vec<String>>>()?;
        let fields = |messages: &[String]| {
            summary(
                self.errors
                    .iter()
                    .zip(messages)
                    .map(|(f, m)| (f.pointer.as_str(), m.as_str())),
            )
        };
        let english: Vec<String> = self.errors.iter().map(|f| f.message.clone()).collect();
        let detail = if !self.errors.is_empty() && self.detail == fields(&english) {
            fields(&messages)
        } else {
            translate(&self.detail, language)?
        };
        Some((detail, messages))
    }

    /// The problem document as JSON text, in `language` where the catalogue translates all
    /// its text and in English otherwise, with the language it is written in.
    #[must_use]
    pub fn document_in(&self, language: Language) -> (Language, String) {
        let (language, detail, messages) = match self.texts_in(language) {
            Some((detail, messages)) => (language, detail, messages),
            None => {
                if language != Language::En {
                    tracing::debug!(detail = %self.detail, language = language.tag(), "no translation");
                }
                let messages = self.errors.iter().map(|f| f.message.clone()).collect();
                (Language::En, self.detail.clone(), messages)
            }
        };
        let mut body = Map::new();
        body.insert(
            "type".into(),
            format!("/docs/problems#{}", self.code).into(),
        );
        body.insert("title".into(), self.title.into());
        body.insert("status".into(), self.status.as_u16().into());
        body.insert("detail".into(), detail.into());
        body.insert("code".into(), self.code.into());
        body.extend(self.extra.clone());
        if !self.errors.is_empty() {
            let errors: Vec<Value> = self
                .errors
                .iter()
                .zip(messages)
                .map(|(f, message)| json!({"pointer": f.pointer, "detail": message}))
                .collect();
            body.insert("errors".into(), errors.into());
        }
        (language, Value::Object(body).to_string())
    }

    /// The problem document in English, as JSON text (for answers written below the
    /// router, where no request language is known).
    #[must_use]
    pub fn document(&self) -> String {
        self.document_in(Language::En).1
    }

    /// The problem response, in `language` where the catalogue translates all its text
    /// and in English otherwise.
    #[must_use]
    pub fn render(self, language: Language) -> Response {
        let (language, document) = self.document_in(language);
        let mut response = (self.status, document).into_response();
        let headers = response.headers_mut();
        headers.insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/problem+json"),
        );
        headers.insert(
            header::CONTENT_LANGUAGE,
            HeaderValue::from_static(language.tag()),
        );
        headers.append(header::VARY, HeaderValue::from_static("accept-language"));
        if let Some(s) = self.retry_after_s {
            headers.insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        if self.status == StatusCode::UNAUTHORIZED {
            headers.insert(
                header::WWW_AUTHENTICATE,
                HeaderValue::from_static("Bearer realm=\"quartercar\""),
            );
        }
        response
    }
}

impl IntoResponse for ApiError {
    /// The problem document in the language of the request being handled.
    fn into_response(self) -> Response {
        self.render(super::locale::current())
    }
}

/// Result of a handler.
pub type ApiResult<T> = Result<T, ApiError>;
