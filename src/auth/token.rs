//! API tokens: `qc_`, 43 base62 characters carrying 256 random bits, and 6 base62
//! characters of the CRC32 of those 43 (52 characters in all).
//!
//! The fixed prefix and the checksum, as in GitHub's tokens, let a secret scanner
//! recognise a leaked token with no false alarm, and let the server refuse a mistyped or
//! truncated token before any database lookup. The checksum is no secret and no
//! signature: the random part is the credential.
//!
//! The store keeps the token's [`lookup`](ApiToken::lookup) (the first 8 random
//! characters, an indexed column that also tells tokens apart in a list) and its
//! [`sha256_hex`](ApiToken::sha256_hex); the token text is printed once, when it is
//! created, and never again: `Debug` shows only the lookup and there is no `Display`.

use super::{base62, digest, random_bytes};
use std::fmt;

/// What every token starts with.
pub const TOKEN_PREFIX: &str = "qc_";
/// Characters of the random part.
const RANDOM_LEN: usize = 43;
/// Characters of the checksum.
const CHECKSUM_LEN: usize = 6;
/// Characters of a whole token.
pub const TOKEN_LEN: usize = TOKEN_PREFIX.len() + RANDOM_LEN + CHECKSUM_LEN;
/// Characters of the lookup, the stored prefix of the random part.
pub const LOOKUP_LEN: usize = 8;

/// Why a text is not a well-formed token. Callers answer every case alike (an invalid
/// token); the cases are for logs and tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum TokenFormatError {
    #[error("a token starts with `{TOKEN_PREFIX}`")]
    Prefix,
    #[error("a token has {TOKEN_LEN} characters")]
    Length,
    #[error("a token has only the characters 0-9, A-Z and a-z after its prefix")]
    Alphabet,
    #[error("the token's checksum does not match: it was mistyped or cut")]
    Checksum,
}

/// A freshly generated token, whose text is shown once.
#[derive(Clone, PartialEq, Eq)]
pub struct ApiToken(String);

/// A well-formed token a client sent: its lookup and hash are ready for the store.
#[derive(Clone, PartialEq, Eq)]
pub struct ParsedToken(String);

fn checksum(random: &str) -> String {
    base62::encode(
        &crc32fast::hash(random.as_bytes()).to_be_bytes(),
        CHECKSUM_LEN,
    )
}

impl ApiToken {
    /// A token of 256 fresh random bits.
    #[must_use]
    pub fn generate() -> Self {
        let random = base62::encode(&random_bytes::<32>(), RANDOM_LEN);
        Self(format!("{TOKEN_PREFIX}{random}{}", checksum(&random)))
    }

    /// Checks the form of `text` (prefix, length, alphabet, checksum), nothing else.
    ///
    /// # Errors
    /// The first rule `text` breaks.
    pub fn parse(text: &str) -> Result<ParsedToken, TokenFormatError> {
        let rest = text
            .strip_prefix(TOKEN_PREFIX)
            .ok_or(TokenFormatError::Prefix)?;
        if text.len() != TOKEN_LEN {
            return Err(TokenFormatError::Length);
        }
        if !rest.bytes().all(|c| c.is_ascii_alphanumeric()) {
            return Err(TokenFormatError::Alphabet);
        }
        let (random, sum) = rest.split_at(RANDOM_LEN);
        // A random part past 2^256 was never generated; a checksum past 2^32 neither.
        if base62::decode::<32>(random).is_none() || sum != checksum(random) {
            return Err(TokenFormatError::Checksum);
        }
        Ok(ParsedToken(text.to_string()))
    }

    /// The text, for the one time it is shown to its owner.
    #[must_use]
    pub fn expose_secret(&self) -> &str {
        &self.0
    }

    /// The stored lookup: the first [`LOOKUP_LEN`] characters after the prefix.
    #[must_use]
    pub fn lookup(&self) -> &str {
        lookup_of(&self.0)
    }

    /// What the store keeps to recognise the token.
    #[must_use]
    pub fn sha256_hex(&self) -> String {
        digest::sha256_hex(&self.0)
    }
}

impl ParsedToken {
    /// The lookup to find the token's row by.
    #[must_use]
    pub fn lookup(&self) -> &str {
        lookup_of(&self.0)
    }

    /// The hash to compare with the row's, through [`super::hashes_match`].
    #[must_use]
    pub fn sha256_hex(&self) -> String {
        digest::sha256_hex(&self.0)
    }
}

fn lookup_of(token: &str) -> &str {
    &token[TOKEN_PREFIX.len()..TOKEN_PREFIX.len() + LOOKUP_LEN]
}

impl fmt::Debug for ApiToken {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "ApiToken({TOKEN_PREFIX}{}…<redacted>)", self.lookup())
    }
}

impl fmt::Debug for ParsedToken {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "ParsedToken({TOKEN_PREFIX}{}…<redacted>)", self.lookup())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_tokens_parse_and_differ() {
        let (a, b) = (ApiToken::generate(), ApiToken::generate());
        assert_ne!(a, b);
        assert_ne!(a.lookup(), b.lookup());
        for token in [&a, &b] {
            let text = token.expose_secret();
            assert_eq!(text.len(), TOKEN_LEN);
            assert!(text.starts_with("qc_"));
            let parsed = ApiToken::parse(text).expect("a generated token parses");
            assert_eq!(parsed.lookup(), token.lookup());
            assert_eq!(parsed.sha256_hex(), token.sha256_hex());
        }
    }

    #[test]
    fn lookup_and_hash_are_stable() {
        let token = ApiToken::generate();
        assert_eq!(token.lookup(), &token.expose_secret()[3..11]);
        assert_eq!(token.lookup().len(), LOOKUP_LEN);
        assert_eq!(token.sha256_hex(), token.sha256_hex());
        assert_eq!(
            token.sha256_hex(),
            digest::sha256_hex(token.expose_secret())
        );
        assert_eq!(token.sha256_hex().len(), 64);
    }

    #[test]
    fn any_single_character_change_fails() {
        let token = ApiToken::generate();
        let text = token.expose_secret();
        for i in TOKEN_PREFIX.len()..TOKEN_LEN {
            let original = text.as_bytes()[i];
            for replacement in [b'0', b'a', b'Z', b'q'] {
                if replacement == original {
                    continue;
                }
                let mut bytes = text.as_bytes().to_vec();
                bytes[i] = replacement;
                let changed = String::from_utf8(bytes).expect("ASCII");
                assert_eq!(
                    ApiToken::parse(&changed),
                    Err(TokenFormatError::Checksum),
                    "position {i}"
                );
            }
        }
    }

    #[test]
    fn wrong_prefix_length_or_alphabet_fail() {
        let text = ApiToken::generate().expose_secret().to_string();
        let rest = &text[3..];
        assert_eq!(
            ApiToken::parse(&format!("qx_{rest}")),
            Err(TokenFormatError::Prefix)
        );
        assert_eq!(ApiToken::parse(rest), Err(TokenFormatError::Prefix));
        assert_eq!(
            ApiToken::parse(&text[..TOKEN_LEN - 1]),
            Err(TokenFormatError::Length)
        );
        assert_eq!(
            ApiToken::parse(&format!("{text}0")),
            Err(TokenFormatError::Length)
        );
        assert_eq!(ApiToken::parse(""), Err(TokenFormatError::Prefix));
        let mut bad = text.clone().into_bytes();
        bad[10] = b'-';
        assert_eq!(
            ApiToken::parse(&String::from_utf8(bad).expect("ASCII")),
            Err(TokenFormatError::Alphabet)
        );
        // A multi-byte character of the right byte length is no token either.
        let wide = format!("qc_é{}", &text[5..]);
        assert_eq!(wide.len(), TOKEN_LEN);
        assert_eq!(ApiToken::parse(&wide), Err(TokenFormatError::Alphabet));
    }

    #[test]
    fn debug_never_shows_the_secret() {
        let token = ApiToken::generate();
        let shown = format!("{token:?}");
        assert!(shown.contains(token.lookup()));
        assert!(!shown.contains(&token.expose_secret()[11..]));
        let parsed = ApiToken::parse(token.expose_secret()).expect("parses");
        assert!(!format!("{parsed:?}").contains(&token.expose_secret()[11..]));
    }
}
