//! The answers the connection guard writes itself: problem documents as whole HTTP/1.1
//! responses that close the connection, and the recognition of hyper's own bodiless
//! answers to heads it cannot parse.

use crate::api::error::ApiError;
use crate::api::security::CONTENT_SECURITY_POLICY;
use crate::i18n::Language;
use axum::http::StatusCode;
use std::time::{Duration, SystemTime};

/// Why the guard refuses a request before the application sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Refusal {
    /// The line and headers did not arrive within the header timeout.
    HeaderTimeout(Duration),
    /// The request line is longer than this many bytes.
    LineTooLong(usize),
    /// The line and headers take more than this many bytes.
    HeadTooLarge(usize),
    /// More header fields than this.
    TooManyHeaders(usize),
    /// hyper could not parse the head (it answered this status without a body).
    Unparsable(StatusCode),
}

impl Refusal {
    /// The problem the client gets.
    pub(super) fn problem(self) -> ApiError {
        match self {
            Self::HeaderTimeout(after) => ApiError::new(
                StatusCode::REQUEST_TIMEOUT,
                "header_timeout",
                "Request head too slow",
                format!(
                    "the request line and headers did not arrive within {} s of their first \
                     byte (serve --header-timeout-seconds)",
                    after.as_secs()
                ),
            ),
            Self::LineTooLong(limit) => uri_too_long(limit),
            Self::HeadTooLarge(limit) => ApiError::new(
                StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
                "headers_too_large",
                "Request headers too large",
                format!(
                    "the request line and headers take more than {limit} bytes \
                     (serve --max-header-bytes)"
                ),
            ),
            Self::TooManyHeaders(limit) => ApiError::new(
                StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
                "headers_too_large",
                "Request headers too large",
                format!("the request has more than {limit} header fields"),
            ),
            Self::Unparsable(StatusCode::URI_TOO_LONG) => {
                uri_too_long(super::MAX_REQUEST_LINE_BYTES)
            }
            Self::Unparsable(StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE) => ApiError::new(
                StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
                "headers_too_large",
                "Request headers too large",
                "the request's headers are larger than the server accepts",
            ),
            Self::Unparsable(status) => ApiError::new(
                status,
                "bad_request",
                "Malformed request",
                "the request is not valid HTTP/1.1: its request line or a header field \
                 cannot be parsed",
            ),
        }
    }
}

fn uri_too_long(limit: usize) -> ApiError {
    ApiError::new(
        StatusCode::URI_TOO_LONG,
        "uri_too_long",
        "Request line too long",
        format!(
            "the request line is longer than {limit} bytes: send long lists (of run ids, \
             say) in the body of a POST where the route takes one"
        ),
    )
}

/// `problem` as a whole HTTP/1.1 response that closes the connection, with the headers
/// every answer of the server carries, in `language` where the catalogue translates it.
pub(super) fn response(problem: &ApiError, language: Language) -> Vec<u8> {
    let (language, body) = problem.document_in(language);
    let status = problem.status;
    format!(
        "HTTP/1.1 {} {}\r\ncontent-type: application/problem+json\r\n\
         content-length: {}\r\ncontent-language: {}\r\nvary: accept-language\r\n\
         connection: close\r\ndate: {}\r\n\
         content-security-policy: {CONTENT_SECURITY_POLICY}\r\n\
         x-content-type-options: nosniff\r\nreferrer-policy: same-origin\r\n\r\n{body}",
        status.as_u16(),
        status.canonical_reason().unwrap_or(""),
        body.len(),
        language.tag(),
        httpdate::fmt_http_date(SystemTime::now()),
    )
    .into_bytes()
}

/// The status of hyper's automatic answer to a head it could not parse, when `written`
/// is one: a whole head of status 400, 414 or 431 with no body and no `Content-Type`.
/// The application's answers always have a body and a type, so none is mistaken for it.
pub(super) fn hypers_own_refusal(written: &[u8]) -> Option<StatusCode> {
    let end = find(written, b"\r\n\r\n")?;
    let head = written[..end + 2].to_ascii_lowercase();
    let status = match head.get(..12)? {
        b"http/1.1 400" | b"http/1.0 400" => StatusCode::BAD_REQUEST,
        b"http/1.1 414" | b"http/1.0 414" => StatusCode::URI_TOO_LONG,
        b"http/1.1 431" | b"http/1.0 431" => StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
        _ => return None,
    };
    let bodiless = find(&head, b"\r\ncontent-length: 0\r\n").is_some();
    let typed = find(&head, b"\r\ncontent-type:").is_some();
    (bodiless && !typed).then_some(status)
}

/// Where `needle` first occurs in `haystack`.
fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refusal_is_a_whole_closing_response_with_a_problem_body() {
        let bytes = response(&Refusal::LineTooLong(16384).problem(), Language::En);
        let text = String::from_utf8(bytes).unwrap();
        let (head, body) = text.split_once("\r\n\r\n").unwrap();
        assert!(head.starts_with("HTTP/1.1 414 URI Too Long\r\n"), "{head}");
        assert!(head.contains("\r\ncontent-type: application/problem+json"));
        assert!(head.contains(&format!("\r\ncontent-length: {}", body.len())));
        assert!(head.contains("\r\nconnection: close"));
        let doc: serde_json::Value = serde_json::from_str(body).unwrap();
        assert_eq!(
            (doc["status"].as_u64(), doc["code"].as_str()),
            (Some(414), Some("uri_too_long"))
        );
    }

    #[test]
    fn only_hypers_bodiless_refusals_are_recognised() {
        let hyper = b"HTTP/1.1 431 Request Header Fields Too Large\r\ncontent-length: 0\r\ndate: Mon, 01 Jan 2024 00:00:00 GMT\r\n\r\n";
        assert_eq!(
            hypers_own_refusal(hyper),
            Some(StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE)
        );
        let ours = response(
            &Refusal::Unparsable(StatusCode::BAD_REQUEST).problem(),
            Language::PtBr,
        );
        assert_eq!(hypers_own_refusal(&ours), None);
        for other in [
            &b"HTTP/1.1 200 OK\r\ncontent-length: 0\r\n\r\n"[..],
            b"HTTP/1.1 400 Bad Request\r\ncontent-length: 0\r\n",
            b"HTTP/1.1 400 Bad Request\r\ncontent-length: 12\r\n\r\n",
            b"{\"a\": 1}",
        ] {
            assert_eq!(hypers_own_refusal(other), None);
        }
    }
}
