//! The language of a request: read from its `Accept-Language` headers by a middleware
//! around the whole application, and held for the request's task, where problem documents
//! are rendered ([`super::error`]) in it.

use crate::i18n::Language;
use axum::extract::Request;
use axum::http::header;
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
    LANGUAGE.scope(language, next.run(request)).await
}

/// The language of the request being handled (English outside of one).
#[must_use]
pub fn current() -> Language {
    LANGUAGE.try_with(|l| *l).unwrap_or_default()
}
