//! `Idempotency-Key`: the header that makes a job's submission, or an upload, safe to retry.
//!
//! A client that sent `POST /simulations`, `/sweeps`, `/fits` or `/experiments` and got no
//! answer (the connection broke, or the database went away while the request was being
//! committed) cannot know whether the job was queued or the upload stored. Sent with a key
//! of its choosing, the same request can be repeated: the first one queues the job (or
//! stores the run), and every repetition by the same caller is answered with that job (or
//! run) instead of another. The key is a token of 1 to 255
//! visible ASCII characters other than `"`, `\` and `,` (a UUID is usual), in one field,
//! bare or as a structured-field string (`"…"`, as the IETF draft writes it). A key sent again with another request is refused
//! (`422 idempotency_key_reused`). Keys are the caller's own (another caller's equal key
//! names another job) and last as long as the job or the run.

use super::error::ApiError;
use crate::service::Retry;
use axum::extract::FromRequestParts;
use axum::http::request::Parts;

/// The header's name.
pub const HEADER: &str = "Idempotency-Key";

/// Longest key, in characters.
pub const MAX_LEN: usize = 255;

/// The request's `Idempotency-Key`, checked.
pub struct IdempotencyKey(pub Option<String>);

impl IdempotencyKey {
    /// The retry of a submission to `route` of `request` under this key, if there is one:
    /// the request's fingerprint is the SHA-256 of the route and the request as the
    /// server reads it (so equal requests written differently are one request).
    #[must_use]
    pub fn retry(self, route: &str, request: &impl serde::Serialize) -> Option<Retry> {
        Retry::of(self.0?, route, request)
    }
}

/// The header as the contract documents it.
#[derive(utoipa::IntoParams)]
#[into_params(parameter_in = Header)]
pub struct KeyHeader {
    /// A key of the caller's choosing (a UUID, say) that makes this request safe to
    /// retry: the same request with the same key is answered with the job the first one
    /// queued (or the run it stored), instead of another.
    #[param(
        rename = "Idempotency-Key",
        nullable = false,
        min_length = 1,
        max_length = 257,
        pattern = r#"^("[!#-+\--\[\]-~]{1,255}"|[!#-+\--\[\]-~]{1,255})$"#
    )]
    pub key: Option<String>,
}

impl<S: Send + Sync> FromRequestParts<S> for IdempotencyKey {
    type Rejection = ApiError;

    /// # Errors
    /// `invalid_parameters` naming the header when it is repeated or not a key.
    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, ApiError> {
        let mut values = parts.headers.get_all(HEADER).iter();
        let Some(value) = values.next() else {
            return Ok(Self(None));
        };
        let bad = || {
            ApiError::bad_parameter(
                HEADER,
                format!("{HEADER} must be one key of 1 to {MAX_LEN} visible ASCII characters"),
            )
        };
        if values.next().is_some() {
            return Err(bad());
        }
        parse(value.as_bytes())
            .map(|key| Self(Some(key.to_string())))
            .ok_or_else(bad)
    }
}

/// The key a header value holds: the value, or the string it quotes; `None` when that is
/// empty, longer than [`MAX_LEN`] or holds anything but visible ASCII other than `"`,
/// `\` and `,` (the comma that joins repeated fields).
fn parse(value: &[u8]) -> Option<&str> {
    let key = value
        .strip_prefix(b"\"")
        .and_then(|v| v.strip_suffix(b"\""))
        .unwrap_or(value);
    let visible = |b: &u8| b.is_ascii_graphic() && !matches!(b, b'"' | b'\\' | b',');
    (!key.is_empty() && key.len() <= MAX_LEN && key.iter().all(visible))
        .then(|| std::str::from_utf8(key).ok())
        .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_is_a_bare_or_quoted_token_of_visible_ascii() {
        assert_eq!(
            parse(b"8e03978e-40d5-43e8-bc93-6894a57f9324"),
            Some("8e03978e-40d5-43e8-bc93-6894a57f9324")
        );
        assert_eq!(parse(b"\"run-7\""), Some("run-7"));
        assert_eq!(parse(&[b'k'; MAX_LEN]), Some(&*"k".repeat(MAX_LEN)));
        for bad in [
            &b""[..],
            b"\"\"",
            b"two words",
            b"\"unclosed",
            b"back\\slash",
            b"k2,k3",
            "cl\u{e9}".as_bytes(),
            b"tab\there",
            &[b'k'; MAX_LEN + 1],
        ] {
            assert_eq!(parse(bad), None, "{}", String::from_utf8_lossy(bad));
        }
    }
}
