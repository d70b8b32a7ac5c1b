//! Extractors whose rejections are problem documents, never axum's plain text.

use super::error::ApiError;
use crate::service::Actor;
use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::header;
use axum::http::request::Parts;
use serde::de::DeserializeOwned;

/// A JSON body read with error pointers (`wire::parse_json`), declared as JSON by its
/// `Content-Type`.
pub struct AppJson<T>(pub T);

/// Whether `error`, or an error it was caused by, is the body timeout's (see
/// [`super::router`]).
pub fn is_body_timeout(error: &(dyn std::error::Error + 'static)) -> bool {
    let mut cause = Some(error);
    while let Some(e) = cause {
        if e.is::<tower_http::timeout::TimeoutError>() {
            return true;
        }
        cause = e.source();
    }
    false
}

/// `408 body_timeout`: the body stopped arriving.
#[must_use]
pub fn body_timeout() -> ApiError {
    ApiError::new(
        axum::http::StatusCode::REQUEST_TIMEOUT,
        "body_timeout",
        "Request body too slow",
        "the request body stopped arriving before it was complete (serve --body-timeout-seconds)",
    )
}

fn body_error(e: &axum::extract::rejection::BytesRejection) -> ApiError {
    if e.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
        ApiError::payload_too_large("the request body is larger than the server accepts")
    } else if is_body_timeout(e) {
        body_timeout()
    } else {
        ApiError::new(e.status(), "invalid_body", "Unreadable body", e.body_text())
    }
}

/// Reads the whole body, mapping a size-limit rejection to `payload_too_large`.
///
/// # Errors
/// When the body cannot be read or exceeds the limit.
pub async fn read_body<S: Send + Sync>(req: Request, state: &S) -> Result<Bytes, ApiError> {
    Bytes::from_request(req, state)
        .await
        .map_err(|e| body_error(&e))
}

/// Whether a `Content-Type` value names JSON: `application/json` or a `+json` type, with
/// any parameters (`; charset=utf-8`).
fn is_json(content_type: &str) -> bool {
    let essence = content_type
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
}

impl<T: DeserializeOwned, S: Send + Sync> FromRequest<S> for AppJson<T> {
    type Rejection = ApiError;

    /// # Errors
    /// `unsupported_media_type` (415) unless the body is declared JSON, before it is read.
    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        match req.headers().get(header::CONTENT_TYPE) {
            Some(ct) if ct.to_str().is_ok_and(is_json) => {}
            Some(ct) => {
                return Err(ApiError::unsupported_media_type(format!(
                    "send the body as application/json, not {}",
                    String::from_utf8_lossy(ct.as_bytes())
                )));
            }
            None => {
                return Err(ApiError::unsupported_media_type(
                    "send the body as application/json: the request has no Content-Type",
                ));
            }
        }
        let bytes = read_body(req, state).await?;
        Ok(Self(crate::wire::parse_json(&bytes)?))
    }
}

/// Query parameters, rejecting with `invalid_parameters`.
pub struct AppQuery<T>(pub T);

impl<T: DeserializeOwned, S: Send + Sync> FromRequestParts<S> for AppQuery<T> {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        match axum::extract::Query::<T>::from_request_parts(parts, state).await {
            Ok(q) => Ok(Self(q.0)),
            Err(e) => {
                let text = e.body_text();
                let error = ApiError::new(
                    axum::http::StatusCode::UNPROCESSABLE_ENTITY,
                    "invalid_parameters",
                    "Invalid parameters",
                    text.clone(),
                );
                // serde names the field first: "…query string: t_from: invalid float literal".
                let field = text
                    .strip_prefix("Failed to deserialize query string: ")
                    .and_then(|rest| rest.split_once(": "))
                    .map(|(field, _)| field)
                    .filter(|f| {
                        !f.is_empty() && f.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                    });
                Err(match field {
                    Some(f) => error.with("parameter", f),
                    None => error,
                })
            }
        }
    }
}

/// One path segment (an id).
pub struct AppPath(pub String);

impl<S: Send + Sync> FromRequestParts<S> for AppPath {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        match axum::extract::Path::<String>::from_request_parts(parts, state).await {
            Ok(p) => Ok(Self(p.0)),
            Err(e) => Err(ApiError::bad_parameter("id", e.body_text())),
        }
    }
}

/// The caller the authentication layer resolved for this request (see [`super::auth`]).
/// A handler that takes it is never reached without one: its route's rule requires a
/// caller.
pub struct Acting(pub Actor);

impl<S: Send + Sync> FromRequestParts<S> for Acting {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, ApiError> {
        parts
            .extensions
            .get::<Actor>()
            .cloned()
            .map(Acting)
            .ok_or_else(|| ApiError::unauthenticated("sign in, or send an API token"))
    }
}

impl<S: Send + Sync> axum::extract::OptionalFromRequestParts<S> for Acting {
    type Rejection = std::convert::Infallible;

    async fn from_request_parts(
        parts: &mut Parts,
        _state: &S,
    ) -> Result<Option<Self>, Self::Rejection> {
        Ok(parts.extensions.get::<Actor>().cloned().map(Acting))
    }
}

#[cfg(test)]
mod tests {
    use super::is_json;

    #[test]
    fn json_media_types_with_parameters_and_suffixes() {
        for ct in [
            "application/json",
            "Application/JSON; charset=utf-8",
            "application/problem+json",
        ] {
            assert!(is_json(ct), "{ct}");
        }
        for ct in [
            "",
            "text/plain",
            "text/json",
            "application/jsonp",
            "multipart/form-data",
        ] {
            assert!(!is_json(ct), "{ct}");
        }
    }
}
