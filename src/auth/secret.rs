//! Random 256-bit secrets for page sessions and one-time set-password links.
//!
//! A secret is 43 base62 characters (URL-safe, so it travels in a cookie or a `?link=`
//! query as it is). The store keeps only its [`Secret::sha256_hex`]; the text itself is
//! shown once (a cookie, a printed link) and never logged: `Debug` is redacted and there
//! is no `Display`.

use super::{base62, digest, random_bytes};
use std::fmt;

/// Characters of a secret's text.
pub const SECRET_LEN: usize = 43;

/// A session id or a set-password link's secret.
#[derive(Clone, PartialEq, Eq)]
pub struct Secret(String);

impl Secret {
    /// 256 fresh random bits.
    #[must_use]
    pub fn generate() -> Self {
        Self(base62::encode(&random_bytes::<32>(), SECRET_LEN))
    }

    /// The secret a client sent, or `None` when it cannot be one (wrong length or
    /// alphabet): such a value needs no lookup.
    #[must_use]
    pub fn parse(text: &str) -> Option<Self> {
        (text.len() == SECRET_LEN && base62::decode::<32>(text).is_some())
            .then(|| Self(text.to_string()))
    }

    /// The text, for the one place it is handed out (a cookie, a printed link).
    #[must_use]
    pub fn expose_secret(&self) -> &str {
        &self.0
    }

    /// What the store keeps.
    #[must_use]
    pub fn sha256_hex(&self) -> String {
        digest::sha256_hex(&self.0)
    }
}

impl fmt::Debug for Secret {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Secret(<redacted>)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn secrets_are_distinct_url_safe_parse_back_and_never_debug_print() {
        let (a, b) = (Secret::generate(), Secret::generate());
        assert_ne!(a, b);
        assert_eq!(a.expose_secret().len(), SECRET_LEN);
        assert!(a.expose_secret().bytes().all(|c| c.is_ascii_alphanumeric()));
        assert_eq!(Secret::parse(a.expose_secret()), Some(a.clone()));
        assert_eq!(Secret::parse("short"), None);
        assert_eq!(Secret::parse(&"-".repeat(SECRET_LEN)), None);
        assert_eq!(a.sha256_hex(), digest::sha256_hex(a.expose_secret()));
        assert!(!format!("{a:?}").contains(a.expose_secret()));
    }
}
