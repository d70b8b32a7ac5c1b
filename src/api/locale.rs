//! The language of a request: read from its `Accept-Language` headers by a middleware
//! around the whole application, and held for the request's task, where problem documents
//! are rendered ([`super::error`]) in it, and the reasons jobs did not succeed. Its JSON
//! answers say `Vary: Accept-Language`.

use crate::i18n::Language;
use axum::extract::Request;
use axum::http::{HeaderValue, header};
use axum::middleware::Next;
use axum::response::Response;

tokio::task_local! {
    static LANGUAGE: Language;
}

/// Runs the request with the language its `Accept-Language` headers choose.
pub async fn negotiate(request: Request, next: Next) -> Response {
    let values: Vec<&str> = request
        .headers()
        .get_all(header::ACCEPT_LANGUAGE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .collect();
    let language = Language::negotiate(&values.join(","));
    let mut response = LANGUAGE.scope(language, next.run(request)).await;
    // A JSON document may hold text in the request's language (why a job failed): caches
    // keep one per `Accept-Language`, as for problem documents.
    let headers = response.headers_mut();
    let json = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    let varies = headers.get_all(header::VARY).iter().any(|v| {
        v.to_str()
            .is_ok_and(|v| v.to_ascii_lowercase().contains("accept-language"))
    });
    if json && !varies {
        headers.append(header::VARY, HeaderValue::from_static("accept-language"));
    }
    response
}

/// The language of the request being handled (English outside of one).
#[must_use]
pub fn current() -> Language {
    LANGUAGE.try_with(|l| *l).unwrap_or_default()
}
