//! What every response carries and every cookie-borne change must prove.
//!
//! - Headers on every answer (pages, documents, problems): a Content-Security-Policy that
//!   allows only the server's own scripts, styles, images and connections and no framing
//!   (the pages hold no inline script or style), `X-Content-Type-Options: nosniff` and
//!   `Referrer-Policy: same-origin`.
//! - Cross-site requests: a state-changing request authenticated by the session cookie
//!   must come from the server's own pages. Browsers say so in `Sec-Fetch-Site`
//!   (`same-origin`); older ones send `Origin`, which must then name this server's own
//!   host. Bearer-token requests carry no ambient credential and are exempt.
//! - A personal server's authority is ambient too (whoever reaches loopback is its
//!   owner), so a change there is refused when a browser says it comes from another
//!   site's page ([`is_cross_site`]): a page elsewhere cannot post a form or a `text/plain`
//!   upload to the student's own server. Scripts send neither header and are served.

use axum::extract::Request;
use axum::http::{HeaderMap, HeaderValue, header};
use axum::middleware::Next;
use axum::response::Response;

pub const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; img-src 'self' data: blob:; \
    object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/// Adds the security headers to every response.
pub async fn headers(request: Request, next: Next) -> Response {
    let mut response = next.run(request).await;
    let headers = response.headers_mut();
    headers.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(CONTENT_SECURITY_POLICY),
    );
    headers.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    headers.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("same-origin"),
    );
    response
}

/// Whether a request comes from this server's own pages: `Sec-Fetch-Site: same-origin`,
/// or without it an `Origin` whose host is the request's `Host`. A request with neither
/// is refused (browsers send at least one of them on every cross-site form post).
#[must_use]
pub fn is_same_origin(headers: &HeaderMap) -> bool {
    if let Some(site) = headers.get("sec-fetch-site") {
        return site.as_bytes() == b"same-origin";
    }
    let (Some(origin), Some(host)) = (
        headers.get(header::ORIGIN).and_then(|v| v.to_str().ok()),
        headers.get(header::HOST).and_then(|v| v.to_str().ok()),
    ) else {
        return false;
    };
    names_host(origin, host)
}

/// Whether a browser says the request was made by another site's page: `Sec-Fetch-Site`
/// other than `same-origin` (or `none`, a request the user typed), or without it an
/// `Origin` that does not name the request's `Host` (`null` included). A request with
/// neither header, as scripts send, is not cross-site.
#[must_use]
pub fn is_cross_site(headers: &HeaderMap) -> bool {
    if let Some(site) = headers.get("sec-fetch-site") {
        return !matches!(site.as_bytes(), b"same-origin" | b"none");
    }
    let Some(origin) = headers.get(header::ORIGIN) else {
        return false;
    };
    let host = headers.get(header::HOST).and_then(|v| v.to_str().ok());
    match (origin.to_str(), host) {
        (Ok(origin), Some(host)) => !names_host(origin, host),
        _ => true,
    }
}

/// Whether the origin `http(s)://host[:port]` is `host` (with its port, as `Host` has it).
fn names_host(origin: &str, host: &str) -> bool {
    origin
        .strip_prefix("http://")
        .or_else(|| origin.strip_prefix("https://"))
        .is_some_and(|rest| rest.eq_ignore_ascii_case(host))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(pairs: &[(&'static str, &'static str)]) -> HeaderMap {
        let mut h = HeaderMap::new();
        for (k, v) in pairs {
            h.insert(*k, HeaderValue::from_static(v));
        }
        h
    }

    #[test]
    fn only_what_a_browser_says_is_another_sites_is_cross_site() {
        // Scripts send neither header.
        assert!(!is_cross_site(&with(&[("host", "localhost:8080")])));
        for same in [
            &[("sec-fetch-site", "same-origin")][..],
            &[("sec-fetch-site", "none")],
            &[
                ("origin", "http://localhost:8080"),
                ("host", "localhost:8080"),
            ],
        ] {
            assert!(!is_cross_site(&with(same)), "{same:?}");
        }
        for cross in [
            &[("sec-fetch-site", "cross-site")][..],
            &[("sec-fetch-site", "same-site")],
            &[
                ("origin", "http://evil.example"),
                ("host", "localhost:8080"),
            ],
            &[
                ("origin", "http://localhost:9999"),
                ("host", "localhost:8080"),
            ],
            &[("origin", "null"), ("host", "localhost:8080")],
            &[("origin", "http://localhost:8080")],
        ] {
            assert!(is_cross_site(&with(cross)), "{cross:?}");
        }
    }

    #[test]
    fn only_the_servers_own_pages_count_as_same_origin() {
        assert!(is_same_origin(&with(&[("sec-fetch-site", "same-origin")])));
        assert!(!is_same_origin(&with(&[("sec-fetch-site", "cross-site")])));
        assert!(!is_same_origin(&with(&[("sec-fetch-site", "same-site")])));
        // Sec-Fetch-Site decides when present, whatever Origin says.
        assert!(!is_same_origin(&with(&[
            ("sec-fetch-site", "cross-site"),
            ("origin", "http://lab:8080"),
            ("host", "lab:8080")
        ])));
        assert!(is_same_origin(&with(&[
            ("origin", "http://lab:8080"),
            ("host", "lab:8080")
        ])));
        assert!(!is_same_origin(&with(&[
            ("origin", "http://evil.example"),
            ("host", "lab:8080")
        ])));
        assert!(!is_same_origin(&with(&[
            ("origin", "null"),
            ("host", "lab:8080")
        ])));
        assert!(!is_same_origin(&with(&[("host", "lab:8080")])));
    }
}
