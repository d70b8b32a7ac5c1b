//! The digest under which a secret is stored, and its constant-time comparison.
//!
//! Tokens, session ids and set-password links are 256-bit random values, so a fast hash
//! is the right one: nobody can guess their way to a preimage, and a stolen database
//! gives no usable credential.

use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;

/// The lower-case hex SHA-256 of `text`: what the store keeps of a secret.
#[must_use]
pub fn sha256_hex(text: &str) -> String {
    format!("{:x}", Sha256::digest(text.as_bytes()))
}

/// Whether two stored digests are equal, in time that does not depend on where they
/// first differ (the lengths are public: both are 64 hex digits).
#[must_use]
pub fn hashes_match(a: &str, b: &str) -> bool {
    a.len() == b.len() && bool::from(a.as_bytes().ct_eq(b.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digests_are_sha256_in_lower_case_hex() {
        assert_eq!(
            sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert!(hashes_match(&sha256_hex("x"), &sha256_hex("x")));
        assert!(!hashes_match(&sha256_hex("x"), &sha256_hex("y")));
        assert!(!hashes_match("ab", "abc"));
    }
}
